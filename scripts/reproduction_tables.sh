#!/usr/bin/env bash
# Prints the result tables of REPRODUCTION.md from results/ (the committed small files): the
# short runs in results/fig*/, then the paper's protocol (issue 13) in results/paper/fig*/ with
# the score every 50 epochs (every 10 on 5x5), then the measures behind the verdicts for every
# pair of curves a claim compares (scripts/compare_curves.py) that both have runs.
set -euo pipefail
cd "$(dirname "$0")/.."
for dir in results/fig*/; do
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
      pairs="adaptive:static-10000 adaptive:static-2500 adaptive:static-500 adaptive:static-100"
      ;;
    *) pairs="shaping:plain" ;;
  esac
  for pair in $pairs; do
    a=${pair%%:*} b=${pair#*:}
    [ -d "$dir/$a" ] && [ -d "$dir/$b" ] || continue
    python3 scripts/compare_curves.py "$a" "$b" "$dir"
    echo
  done
done
