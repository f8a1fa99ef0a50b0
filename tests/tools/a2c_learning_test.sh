#!/usr/bin/env bash
# A2C with shaping learns the paper's 5x5 grid from the command line: some greedy test session
# reaches the goal within 15 epochs of 2,500 steps (the defaults: 16 actors, rollouts of 5, lr 0.0003; the runs
# measured while writing it first succeeded at epoch 7). Its policy exported as rlsw f32 and
# int8 acts as the run did: eval's greedy session from the start ends as the run's last test
# session did, and the int8 file's greedy actions match the f32 file's on every state.
# Usage: a2c_learning_test.sh SIM EXPORT DIR
set -euo pipefail
sim=$1
export_tool=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
"$sim" train --algo a2c --grid 5 --epochs 15 --seed 1 --quiet --out "$dir/run"
score=$(sed -n 's/^  "final_score": \([0-9]*\),$/\1/p' "$dir/run/summary.json")
[ -n "$score" ] && [ "$score" -ge 1 ] || { echo "no greedy test session reached the goal (score '$score')"; exit 1; }
"$export_tool" --from "$dir/run" --net pi --out "$dir/pi.rlsw" > /dev/null
"$export_tool" --from "$dir/run" --net pi --dtype int8 --out "$dir/pi8.rlsw" > /dev/null
last=$(tail -1 "$dir/run/scores.csv" | cut -d, -f2)
session=$("$sim" eval --weights "$dir/pi.rlsw" --grid 5)
if [ "$last" = 1 ]; then
  echo "$session" | grep -q "test session success" || { echo "the run's last test succeeded, eval's did not: $session"; exit 1; }
else
  echo "$session" | grep -q "test session fail" || { echo "the run's last test failed, eval's did not: $session"; exit 1; }
fi
agreement=$("$sim" eval --weights "$dir/pi8.rlsw" --grid 5 --reference "$dir/pi.rlsw")
echo "$agreement" | grep -q "agrees on 25 of 25 states" || { echo "int8 against f32: $agreement"; exit 1; }
echo "a2c learning: score $score, last test $last; ok"
