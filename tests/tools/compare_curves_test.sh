#!/usr/bin/env bash
# scripts/compare_curves.py on hand-made runs whose every cell was worked out by hand. Read at
# epoch 10 (plain's runs end there, shaping's go on to 12):
#   shaping: tests 0111111111, 0010111111, 0000111111: scores 9, 7, 6; first success 2, 3, 5;
#     9 of 10 by 10, -, -; last 20 tests (all 10) 9, 7, 6;
#   plain: tests 0001010000, 0000011000, 0000000001: scores 2, 2, 1; first success 4, 6, 10;
#     9 of 10 never; last 20 tests 2, 2, 1.
# Pairs shaping better and exact one-sided p over the 20 splits of 6 runs into 3 and 3:
#   score: 9 of 9, only the observed split reaches 9: p 1/20;
#   first success: 2 and 3 beat all three, 5 loses to 4: 8; splits with U >= 8 are {2,3,4} and
#     {2,3,5}: p 2/20;
#   9 of 10: 10 beats the three dashes (3), each dash ties three dashes (6 x 0.5): 6; every
#     split that gives shaping the 10 scores 6, the others 3: p 10/20;
#   first-success means 6.67 over 3.33 = 2.0x, sooner by 4-5 = -1 to 10-2 = 8 epochs;
#   score means 7.33 over 1.67 = 4.4x, +5.7.
# --curves with the two curves' folders gives the same. With --at 6: scores 5, 3, 2 against
#   2, 1, 0: 5 and 3 beat all, 2 ties 2 and beats 1 and 0: 8.5; only the two splits {5,3,2}
#   (either 2) reach it: p 2/20.
set -euo pipefail
script=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# shellcheck source=hand_made_run.sh
source "$(dirname "$0")/hand_made_run.sh"
run() { hand_made_run "$dir/fig4-5x5/$1" 1 1.0 "${@:2}"; }  # run CURVE/SEED SUCCESS...
run shaping/seed1 0 1 1 1 1 1 1 1 1 1 1 1
run shaping/seed2 0 0 1 0 1 1 1 1 1 1 0 0
run shaping/seed3 0 0 0 0 1 1 1 1 1 1 1 1
run plain/seed1 0 0 0 1 0 1 0 0 0 0
run plain/seed2 0 0 0 0 0 1 1 0 0 0
run plain/seed3 0 0 0 0 0 0 0 0 0 1
fail() { printf 'compare_curves: %s\n' "$*"; exit 1; }

got=$(python3 "$script" shaping plain "$dir/fig4-5x5")
want='| score at epoch 10 | 9, 7, 6 | 2, 2, 1 | 9 of 9 | 0.050 |
| first success (epoch) | 2, 3, 5 | 4, 6, 10 | 8 of 9 | 0.100 |
| 9 of 10 tests by epoch | 10, -, - | -, -, - | 6 of 9 | 0.500 |
| successes in the last 20 tests | 9, 7, 6 | 2, 2, 1 | 9 of 9 | 0.050 |
- first success, plain over shaping (means): 2.0x (7 against 3); shaping sooner by -1 to 8 epochs over every pair
- score at epoch 10, shaping over plain (means): 4.4x, 7.3 against 1.7 (+5.7 successes)'
rows=$(grep -E '^(\| (score|first|9 of|successes)|- )' <<<"$got")
[ "$rows" = "$want" ] || fail "got"$'\n'"$got"$'\n'"want"$'\n'"$want"
grep -q 'shaping against plain, at epoch 10 (3 and 3 seeds)' <<<"$got" || fail "header: $got"

# --curves: the same two curves named by their folders give the same rows.
got=$(python3 "$script" --curves "$dir/fig4-5x5/shaping/" "$dir//fig4-5x5/plain")
[ "$(grep -E '^(\| (score|first|9 of|successes)|- )' <<<"$got" | sed 's|fig4-5x5/||g')" = "$want" ] ||
  fail "--curves: $got"
grep -q '^### fig4-5x5/shaping against fig4-5x5/plain, at epoch 10 (3 and 3 seeds)$' <<<"$got" ||
  fail "--curves header: $got"
err=$(python3 "$script" --curves "$dir/fig4-5x5/shaping" "$dir" 2>&1 >/dev/null) && fail "--curves ran"
[ "$err" = "compare_curves.py: $dir: no seed<k>/scores.csv with an epoch" ] || fail "--curves: $err"

got=$(python3 "$script" --at 6 shaping plain "$dir/fig4-5x5" | grep '^| score')
[ "$got" = '| score at epoch 6 | 5, 3, 2 | 2, 1, 0 | 8.5 of 9 | 0.100 |' ] || fail "--at 6: $got"

# A run that never succeeded leaves no first-success ratio (plain at epoch 9).
got=$(python3 "$script" --at 9 shaping plain "$dir/fig4-5x5")
grep -qx -- '- first success: 1 run(s) never succeeded by epoch 9, so no ratio' <<<"$got" ||
  fail "--at 9: $got"

err=$(python3 "$script" --at 11 shaping plain "$dir/fig4-5x5" 2>&1 >/dev/null) && fail "--at 11 ran"
[ "$err" = "compare_curves.py: $dir/fig4-5x5: --at 11 is past epoch 10, the last one every run reached" ] ||
  fail "--at 11: $err"
err=$(python3 "$script" shaping static-500 "$dir/fig4-5x5" 2>&1 >/dev/null) && fail "a missing curve ran"
[ "$err" = "compare_curves.py: $dir/fig4-5x5: no curve 'static-500' (has: shaping, plain)" ] ||
  fail "missing curve: $err"
err=$(python3 "$script" shaping plain "$dir/none" 2>&1 >/dev/null) && fail "a missing folder ran"
[ "$err" = "compare_curves.py: $dir/none: not a directory" ] || fail "missing folder: $err"
echo "compare_curves: ok"
