#!/usr/bin/env bash
# A3C with shaping learns the paper's 5x5 grid from the command line: some greedy test session
# reaches the goal within 15 epochs of 2,500 steps, with 4 learner threads at the default rate
# (0.0001; the run measured while choosing it first succeeded at epoch 7) and no heap after
# startup. Asynchronous, so not the same run twice: the bound is loose.
# Usage: a3c_learning_test.sh SIM DIR
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
"$sim" train --algo a3c --grid 5 --actors 4 --epochs 15 --seed 1 --quiet --out "$dir/run"
score=$(sed -n 's/^  "final_score": \([0-9]*\),$/\1/p' "$dir/run/summary.json")
[ -n "$score" ] && [ "$score" -ge 1 ] || { echo "no greedy test session reached the goal (score '$score')"; exit 1; }
grep -q '"heap_allocations_after_startup": 0,' "$dir/run/summary.json" ||
  { echo "the run allocated after startup"; exit 1; }
first=$(sed -n 's/^  "first_success_epoch": \([0-9]*\),$/\1/p' "$dir/run/summary.json")
echo "a3c learning: score $score, first success at epoch $first; ok"
