#!/usr/bin/env bash
# scripts/results_table.py on hand-made runs whose every column was worked out by hand (a run's
# target updates are its epoch times a per-run rate, so the count read shows which epoch was read):
#   shaping/seed1, 12 epochs, tests 0 1 0 1 1 1 1 1 1 1 1 1, 2 updates an epoch: final score 10,
#     steady from 4 (every test from epoch 4 on succeeded), 9 of 10 by 11 (epochs 1-10 hold 8
#     successes, 2-11 hold 9), first success 2, 10 successes in its last 20 tests (all 12), 24;
#   shaping/seed2, 12 epochs, no success, 3 an epoch: 0, -, -, -, 0, 36;
#   plain/seed1, 11 epochs, read to 10 because its other seed has 10, every test a success, 5 an
#     epoch: 10, 1, 10, 1, 10 (of the 10 read), 50 (epoch 10's count, not epoch 11's 55);
#   plain/seed2, 10 epochs, tests 1 0 1 0 1 0 1 0 1 1, 2 an epoch: 6, 9, -, 1, 6, 20.
# Every epoch took 360 s; plain/seed2 is listed in reused.txt: own runs 12 + 12 + 11 epochs =
# 12,600 s = 3.5 core-hours, the reused one 10 epochs = 1.0.
set -euo pipefail
script=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# shellcheck source=hand_made_run.sh
source "$(dirname "$0")/hand_made_run.sh"
run() { hand_made_run "$dir/fig4-5x5/$1" "$2" 360.0 "${@:3}"; }  # run CURVE/SEED RATE SUCCESS...
run shaping/seed1 2 0 1 0 1 1 1 1 1 1 1 1 1
run shaping/seed2 3 0 0 0 0 0 0 0 0 0 0 0 0
run plain/seed1 5 1 1 1 1 1 1 1 1 1 1 1
run plain/seed2 2 1 0 1 0 1 0 1 0 1 1
echo "plain/seed2 -> ../fig3-5x5/static-500/seed2" > "$dir/fig4-5x5/reused.txt"

got=$(python3 "$script" "$dir/fig4-5x5" | grep -E '^\| (shaping|plain) ')
want='| shaping | 2 | 12 | 5.0 (0-10) | 4, - | 11, - | 2, - | 5.0 | 30 |
| plain | 2 | 10 | 8.0 (6-10) | 1, 9 | 10, - | 1, 1 | 8.0 | 35 |'
if [ "$got" != "$want" ]; then
  printf 'results_table: got\n%s\nwant\n%s\n' "$got" "$want"
  exit 1
fi
got=$(python3 "$script" "$dir/fig4-5x5" | grep '^compute:')
want='compute: 3.5 core-hours in 3 runs, and 1.0 in 1 run reused from another figure (counted there)'
[ "$got" = "$want" ] || { printf 'compute: got\n%s\nwant\n%s\n' "$got" "$want"; exit 1; }
# --every: the score at epochs 5 and 10 (seed by seed: 3 and 0, 5 and 3; 8 and 0, 10 and 6), and
# at 11 with a seed short of it (shaping 9 and 0; plain seed 1's 11 only).
got=$(python3 "$script" --every 5 "$dir/fig4-5x5" | grep -E '^\| [0-9]+ \|')
want='| 5 | 1.5 (0-3) | 4.0 (3-5) |
| 10 | 4.0 (0-8) | 8.0 (6-10) |'
[ "$got" = "$want" ] || { printf 'every 5: got\n%s\nwant\n%s\n' "$got" "$want"; exit 1; }
got=$(python3 "$script" --every 11 "$dir/fig4-5x5" | grep -E '^\| [0-9]+ \|')
want='| 11 | 4.5 (0-9) | 11.0 (11-11, 1 of 2 seeds) |'
[ "$got" = "$want" ] || { printf 'every 11: got\n%s\nwant\n%s\n' "$got" "$want"; exit 1; }
if python3 "$script" --every 0 "$dir/fig4-5x5" > /dev/null 2>&1; then
  echo "--every 0 was accepted"
  exit 1
fi
# An actor-critic folder: no target updates ("-"), and the sampled test's score beside them.
# seed1 greedy 0 1 1, sampled 1 1 1: score 2, steady from 2, first 2, sampled 3; seed2 greedy
# 0 0 1, sampled 0 1 1: 1, 3, 3, 2.
a2c_run() {
  mkdir -p "$dir/a2c-5x5/shaping/$1"
  {
    echo epoch,test_success,sampled_success,score,sampled_score,env_steps,updates,seconds
    echo "1,0,$2,0,$2,100,20,1.0"
    echo "2,$3,1,$3,$(($2 + 1)),200,40,1.0"
    echo "3,1,1,$(($3 + 1)),$(($2 + 2)),300,60,1.0"
  } > "$dir/a2c-5x5/shaping/$1/scores.csv"
}
a2c_run seed1 1 1
a2c_run seed2 0 0
got=$(python3 "$script" "$dir/a2c-5x5" | grep -E '^\| (curve|shaping) ')
want="| curve | runs | epochs | final score mean (min-max) | steady from epoch (per seed) | 9 of 10 tests by epoch (per seed) | first success (per seed) | last 20 tests (mean) | target updates (mean) | sampled test's score (mean) |
| shaping | 2 | 3 | 1.5 (1-2) | 2, 3 | -, - | 2, 3 | 1.5 | - | 2.5 |"
[ "$got" = "$want" ] || { printf 'a2c: got\n%s\nwant\n%s\n' "$got" "$want"; exit 1; }
err=$(python3 "$script" "$dir/no-such-figure" 2>&1 > /dev/null) && { echo "a missing folder was accepted"; exit 1; }
[ "$err" = "results_table.py: $dir/no-such-figure: not a directory" ] || { echo "missing folder: $err"; exit 1; }
echo "results_table: ok"
