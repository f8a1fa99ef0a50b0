#!/usr/bin/env bash
# Prints the result tables of REPRODUCTION.md from results/ (the committed small files): the
# short runs in results/short/fig*/, then the paper's protocol in results/paper/fig*/ with
# the score every 50 epochs (every 10 on 5x5), then the measures behind the verdicts for every
# pair of curves a claim compares (scripts/compare_curves.py) that both have runs: within each
# figure, Fig. 6's curves against Fig. 4's on the same grid, and Fig. 4's shaped curve against
# Fig. 5's.
set -euo pipefail
cd "$(dirname "$0")/.."
for dir in results/short/fig*/; do
  python3 scripts/results_table.py "$dir"
done
for dir in results/paper/fig*/; do
  [ -d "$dir" ] || continue
  case "$dir" in
    *-5x5/) every=10 ;;
    *) every=50 ;;
  esac
  python3 scripts/results_table.py --every "$every" "$dir"
done
for dir in results/paper/fig*/; do
  [ -d "$dir" ] || continue
  case "$dir" in
    */fig3-*)
      # C1: adaptive against every static K, then the static values in the paper's order
      # (K = 100 second on 5x5 and 15x15, larger K slower; K = 500 best static on 30x30).
      pairs="adaptive:static-10000 adaptive:static-2500 adaptive:static-500 adaptive:static-100"
      pairs+=" static-100:static-500 static-500:static-2500 static-2500:static-10000"
      ;;
    *) pairs="shaping:plain" ;;
  esac
  for pair in $pairs; do
    a=${pair%%:*} b=${pair#*:}
    [ -d "$dir/$a" ] && [ -d "$dir/$b" ] || continue
    python3 scripts/compare_curves.py "$a" "$b" "$dir"
    echo
  done
  # Fig. 6's claim is against Fig. 4: epsilon from 0.4 instead of 1.0, same grid, curve by curve.
  # Fig. 5's shaped curve against Fig. 4's is C1 with shaping on: adaptive against K = 500.
  case "$dir" in
    */fig6-*)
      fig4=${dir/fig6-/fig4-}
      for curve in shaping plain; do
        [ -d "$dir/$curve" ] && [ -d "$fig4/$curve" ] || continue
        python3 scripts/compare_curves.py --curves "$dir/$curve" "$fig4/$curve"
        echo
      done
      ;;
    */fig5-*)
      fig4=${dir/fig5-/fig4-}
      if [ -d "$dir/shaping" ] && [ -d "$fig4/shaping" ]; then
        python3 scripts/compare_curves.py --curves "$fig4/shaping" "$dir/shaping"
        echo
      fi
      ;;
  esac
done
