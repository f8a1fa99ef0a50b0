#!/usr/bin/env bash
# Export and eval of A3C runs. An A3C run with one learner is A2C with one actor bit for bit, so
# its pi and P exported (rlsw f32) are byte for byte those of the A2C run of the same flags, read
# through A2C's own loader: the independent reference for what the A3C loader reads. On that run
# int8 pi agrees with f32 pi on all 25 states, eval's greedy session from the start ends as the
# run's last test session did, and `eval --from RUN` is `eval --weights` of the exported f32 pi
# (its session and every state's output). A threaded run of two learners exports in every form
# (pi f32/int8 rlsw and safetensors, P) and verifies. Refused in one line, no file written: --net q
# of an A3C run, and a checkpoint cut short.
# Usage: a3c_export_test.sh SIM EXPORT DIR
set -euo pipefail
sim=$1
export_tool=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
one=(--grid 5 --actors 1 --rollout 4 --steps-per-epoch 200 --p-epochs 3 --epochs 2 --seed 1
  --lr 0.0001 --quiet)
"$sim" train --algo a3c "${one[@]}" --out "$dir/a3c"
"$sim" train --algo a2c "${one[@]}" --out "$dir/a2c"
for run in a3c a2c; do
  "$export_tool" --from "$dir/$run" --net pi --out "$dir/$run-pi.rlsw" > /dev/null
  "$export_tool" --from "$dir/$run" --net p --out "$dir/$run-p.rlsw" > /dev/null
done
cmp "$dir/a3c-pi.rlsw" "$dir/a2c-pi.rlsw" || { echo "A3C's one-learner pi differs from A2C's one-actor pi"; exit 1; }
cmp "$dir/a3c-p.rlsw" "$dir/a2c-p.rlsw" || { echo "A3C's one-learner P differs from A2C's"; exit 1; }

"$export_tool" --from "$dir/a3c" --net pi --dtype int8 --out "$dir/a3c-pi8.rlsw" > /dev/null
agreement=$("$sim" eval --weights "$dir/a3c-pi8.rlsw" --grid 5 --reference "$dir/a3c-pi.rlsw")
echo "$agreement" | grep -q "agrees on 25 of 25 states" || { echo "int8 against f32: $agreement"; exit 1; }
last=$(tail -1 "$dir/a3c/scores.csv" | cut -d, -f2)
session=$("$sim" eval --weights "$dir/a3c-pi.rlsw" --grid 5)
if [ "$last" = 1 ]; then
  echo "$session" | grep -q "test session success" || { echo "the run's last test succeeded, eval's did not: $session"; exit 1; }
else
  echo "$session" | grep -q "test session fail" || { echo "the run's last test failed, eval's did not: $session"; exit 1; }
fi
from=$("$sim" eval --from "$dir/a3c")
[ "${from#*on 5x5}" = "${session#*on 5x5}" ] || { echo "eval --from: $from; eval --weights: $session"; exit 1; }
"$sim" eval --from "$dir/a3c" --dump-q > "$dir/from.csv" 2> /dev/null
"$sim" eval --weights "$dir/a3c-pi.rlsw" --grid 5 --dump-q > "$dir/weights.csv" 2> /dev/null
[ "$(wc -l < "$dir/from.csv")" -eq 26 ] || { echo "eval --from --dump-q: not 25 states"; exit 1; }
cmp "$dir/from.csv" "$dir/weights.csv" || { echo "eval --from's outputs differ from the exported pi's"; exit 1; }

"$sim" train --algo a3c --grid 5 --actors 2 --rollout 4 --steps-per-epoch 200 --p-epochs 3 \
  --epochs 2 --seed 1 --quiet --out "$dir/threaded"
"$export_tool" --from "$dir/threaded" --net pi --out "$dir/t-pi.rlsw" > /dev/null
"$export_tool" --from "$dir/threaded" --net pi --dtype int8 --out "$dir/t-pi8.rlsw" > /dev/null
"$export_tool" --from "$dir/threaded" --net p --out "$dir/t-p.rlsw" > /dev/null
"$export_tool" --from "$dir/threaded" --net pi --out "$dir/t-pi.safetensors" > /dev/null
for file in t-pi t-pi8 t-p; do
  "$export_tool" verify "$dir/$file.rlsw" | grep -q ": ok (rlsw" || { echo "$file does not verify"; exit 1; }
done
grep -a -q '"network":"pi"' "$dir/t-pi.safetensors" || { echo "the safetensors file does not name pi"; exit 1; }

refused() {
  local expect=$1 out=$2
  shift 2
  set +e
  local message
  message=$("$@" 2>&1 > /dev/null)
  local code=$?
  set -e
  [ "$code" -eq 1 ] || { echo "$* exited $code"; exit 1; }
  [ "$(echo "$message" | wc -l)" -eq 1 ] || { echo "more than one line: $message"; exit 1; }
  echo "$message" | grep -q -- "$expect" || { echo "unexpected refusal of $*: $message"; exit 1; }
  [ ! -e "$out" ] || { echo "$* wrote $out"; exit 1; }
}
refused "--net q: the run is --algo a3c; its networks are pi and p" "$dir/q.rlsw" \
  "$export_tool" --from "$dir/threaded" --net q --out "$dir/q.rlsw"
size=$(wc -c < "$dir/threaded/checkpoint")
head -c $((size - 100)) "$dir/threaded/checkpoint" > "$dir/cut"
mv "$dir/cut" "$dir/threaded/checkpoint"
refused "checkpoint" "$dir/cut.rlsw" "$export_tool" --from "$dir/threaded" --net pi --out "$dir/cut.rlsw"
refused "checkpoint" "$dir/none" "$sim" eval --from "$dir/threaded"
echo "a3c export: one learner's pi and P are A2C's, eval --from is the exported pi; ok"
