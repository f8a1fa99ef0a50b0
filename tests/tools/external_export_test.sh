#!/usr/bin/env bash
# A run of --task external exported, over `rlshape-sim serve --task grid --grid 5` (the served
# grid is the grid, frame for frame). int8: its states cannot be chosen, so calibration walks the
# program (the teacher's route of 7 and a random walk of 25, the hello's state count), and the
# file's greedy actions agree with the f32 file's on all 25 of the grid's states. safetensors: the
# metadata names the task by the program (its name, no directory) and the hello the run recorded,
# with no map keys. eval --from runs the run's Q through the program as eval --weights of its
# f32 file does. render --task external is refused in one line, no file written.
# Usage: external_export_test.sh SIM EXPORT DIR
set -euo pipefail
sim=$1
export_tool=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
serve="$sim serve --task grid --grid 5"
"$sim" train --task external --env-cmd "$serve" --steps-per-epoch 300 --replay-start 100 \
  --eps-decay-steps 600 --p-epochs 3 --epochs 1 --quiet --out "$dir/run"

"$export_tool" --from "$dir/run" --net q --out "$dir/q.rlsw" > /dev/null
"$export_tool" --from "$dir/run" --net q --dtype int8 --out "$dir/q8.rlsw" > "$dir/int8.txt"
grep -q "calibrated on 32 frames of the walks: the teacher's route (7) and a random walk (25)" \
  "$dir/int8.txt" || { echo "int8 calibration: $(cat "$dir/int8.txt")"; exit 1; }
"$export_tool" verify "$dir/q8.rlsw" | grep -q ": ok (rlsw v" || { echo "q8 does not verify"; exit 1; }
agreement=$("$sim" eval --weights "$dir/q8.rlsw" --grid 5 --reference "$dir/q.rlsw")
echo "$agreement" | grep -q "agrees on 25 of 25 states" || { echo "int8 against f32: $agreement"; exit 1; }
"$export_tool" --from "$dir/run" --net p --dtype int8 --calibration-states 10 --out "$dir/p8.rlsw" > "$dir/p8.txt"
grep -q "calibrated on 17 frames of the walks: the teacher's route (7) and a random walk (10)" \
  "$dir/p8.txt" || { echo "P int8 with 10 walk steps: $(cat "$dir/p8.txt")"; exit 1; }

"$export_tool" --from "$dir/run" --net q --out "$dir/q.safetensors" > /dev/null
hello=$(sed -n 's/^env-hello=//p' "$dir/run/args")
[ -n "$hello" ] || { echo "the run's args record no hello"; exit 1; }
header=$(head -c 4096 "$dir/q.safetensors" | tr -d '\0')
for field in '"task":"external"' '"env_program":"rlshape-sim"' "\"env_hello\":\"$hello\""; do
  echo "$header" | grep -q -F "$field" || { echo "safetensors metadata lacks $field: $header"; exit 1; }
done
if echo "$header" | grep -q -e '"map"' -e '"map_crc32"'; then
  echo "safetensors metadata still has map keys: $header"
  exit 1
fi

from=$("$sim" eval --from "$dir/run")
weights=$("$sim" eval --weights "$dir/q.rlsw" --task external --env-cmd "$serve")
[ "${from#*(f32, 4 actions) }" = "${weights#*(f32, 4 actions) }" ] ||
  { echo "eval --from: $from; eval --weights: $weights"; exit 1; }

set +e
message=$("$sim" render --task external --env-cmd "$serve" --cell 1 --out "$dir/frame.pgm" 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] || { echo "render --task external exited $code: $message"; exit 1; }
[ "$(echo "$message" | wc -l)" -eq 1 ] || { echo "more than one line: $message"; exit 1; }
echo "$message" | grep -q "its states cannot be chosen, so render has none to draw" ||
  { echo "unexpected refusal: $message"; exit 1; }
[ ! -e "$dir/frame.pgm" ] || { echo "render wrote a file"; exit 1; }
echo "external export: int8 through the program, safetensors named by its hello; ok"
