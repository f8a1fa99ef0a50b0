#!/usr/bin/env bash
# A resumed run is heap-free after startup, like a fresh one: train 2 epochs, resume to 3 (quiet
# and with output to a pipe), and every summary.json must report 0 heap allocations after startup.
# (The bug this guards against: a resumed run opened scores.csv for appending and wrote nothing
# before startup was declared done, so stdio allocated the file's buffer on the first row.)
# Usage: train_resume_heap_test.sh SIM DIR [TASK FLAGS...] (default --grid 5).
set -euo pipefail
sim=$1
dir=$2
shift 2
task=("$@")
[ ${#task[@]} -gt 0 ] || task=(--grid 5)
rm -rf "$dir"
mkdir -p "$dir"
flags=("${task[@]}" --steps-per-epoch 300 --replay-start 100)
heap() { sed -n 's/.*"heap_allocations_after_startup": \([0-9]*\).*/\1/p' "$1/summary.json"; }
for mode in quiet piped; do
  run="$dir/$mode"
  extra=()
  [ "$mode" = quiet ] && extra=(--quiet)
  "$sim" train "${flags[@]}" --epochs 2 "${extra[@]}" --out "$run" > "$dir/$mode-1.log"
  [ "$(heap "$run")" = 0 ] || { echo "$mode: fresh run: $(heap "$run") heap allocations"; exit 1; }
  "$sim" train --out "$run" --resume --epochs 3 "${extra[@]}" > "$dir/$mode-2.log"
  grep -q '"epochs_completed": 3,' "$run/summary.json" || { echo "$mode: did not resume to 3"; exit 1; }
  [ "$(wc -l < "$run/scores.csv")" -eq 4 ] || { echo "$mode: expected 3 score rows"; exit 1; }
  n=$(heap "$run")
  [ "$n" = 0 ] || { echo "$mode: resumed run: $n heap allocation(s) after startup"; exit 1; }
done
echo "resume heap: ok"
