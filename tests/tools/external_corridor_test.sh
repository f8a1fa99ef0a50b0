#!/usr/bin/env bash
# examples/corridor_env.py, the README's external simulator in Python: its teacher's episodes
# recorded through the protocol, and a shaped agent that learns its corridor (a greedy test
# session reaching the goal in at least 3 of the first 5 epochs; the teacher's walk is 7 steps).
# Usage: external_corridor_test.sh SIM PYTHON EXAMPLE DIR
set -euo pipefail
sim=$1
python=$2
example=$3
dir=$4
rm -rf "$dir"
mkdir -p "$dir"
env_cmd="$python $example 8"
"$sim" record --task external --env-cmd "$env_cmd" --out "$dir/demos" > "$dir/record.txt"
grep -q "35 pairs (5 episodes of 7 steps" "$dir/record.txt" || { cat "$dir/record.txt"; exit 1; }
"$sim" train --task external --env-cmd "$env_cmd" --epochs 5 --steps-per-epoch 500 \
  --replay-start 200 --eps-decay-steps 2000 --quiet --out "$dir/run"
score=$(tail -1 "$dir/run/scores.csv" | cut -d, -f3)
[ "$score" -ge 3 ] || { echo "score $score after 5 epochs, expected >= 3"; cat "$dir/run/scores.csv"; exit 1; }
grep -q '"p_teacher_agreement": 1,' "$dir/run/summary.json" || { echo "P does not follow the teacher"; exit 1; }
grep -q '"heap_allocations_after_startup": 0,' "$dir/run/summary.json" || { echo "heap after startup"; exit 1; }
echo "corridor: score $score of 5"
