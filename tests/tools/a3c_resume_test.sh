#!/usr/bin/env bash
# An A3C run of two epochs resumed with --resume to three: the resumed run continues its epochs
# (scores.csv gains the third row, the environment steps go on from the checkpoint's), says it
# resumed and allocated nothing after startup. Not bit-identical to a run never stopped (the
# learners' interleaving is the scheduler's), so counts and files are checked, not bits. A resume
# that changes --actors, or --algo to a2c, is refused in one line and leaves the checkpoint as it
# was.
# Usage: a3c_resume_test.sh SIM DIR
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
flags=(--algo a3c --grid 5 --actors 2 --rollout 4 --steps-per-epoch 200 --p-epochs 3 --quiet)
"$sim" train "${flags[@]}" --epochs 2 --out "$dir/run"
[ "$(wc -l < "$dir/run/scores.csv")" -eq 3 ] || { echo "expected 2 epochs"; exit 1; }
grep -q '"algo": "a3c",' "$dir/run/summary.json" || { echo "summary does not name a3c"; exit 1; }
cp "$dir/run/checkpoint" "$dir/before-refusal"
refused() {
  local expect=$1
  shift
  set +e
  local message
  message=$("$sim" train --out "$dir/run" --resume --epochs 3 --quiet "$@" 2>&1)
  local code=$?
  set -e
  [ "$code" -ne 0 ] || { echo "a resume with $* ran"; exit 1; }
  [ "$(echo "$message" | wc -l)" -eq 1 ] || { echo "more than one line: $message"; exit 1; }
  echo "$message" | grep -q "$expect" || { echo "unexpected refusal of $*: $message"; exit 1; }
  cmp "$dir/before-refusal" "$dir/run/checkpoint" || { echo "the refusal of $* touched the checkpoint"; exit 1; }
}
refused "actors is 2 in the file but 3 in this run" --actors 3
refused "not an a2c checkpoint" --algo a2c
"$sim" train --out "$dir/run" --resume --epochs 3 --quiet
[ "$(wc -l < "$dir/run/scores.csv")" -eq 4 ] || { echo "expected 3 epochs after the resume"; exit 1; }
steps2=$(sed -n 3p "$dir/run/scores.csv" | cut -d, -f6)
steps3=$(sed -n 4p "$dir/run/scores.csv" | cut -d, -f6)
[ "$steps2" -ge 400 ] && [ "$steps3" -ge 600 ] && [ "$steps3" -gt "$steps2" ] ||
  { echo "environment steps $steps2 then $steps3: the resume did not continue"; exit 1; }
grep -q '"resumed": true' "$dir/run/summary.json" || { echo "summary does not say resumed"; exit 1; }
grep -q '"epochs_completed": 3,' "$dir/run/summary.json" || { echo "summary is not at epoch 3"; exit 1; }
grep -q '"heap_allocations_after_startup": 0,' "$dir/run/summary.json" ||
  { echo "the resumed run allocated after startup"; exit 1; }
echo "a3c resume: ok"
