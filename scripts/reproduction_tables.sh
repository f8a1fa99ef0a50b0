#!/usr/bin/env bash
# Prints the result tables of REPRODUCTION.md from results/ (the committed small files): the
# short runs in results/fig*/, then the paper's protocol (issue 13) in results/paper/fig*/ with
# the score every 50 epochs (every 10 on 5x5).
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
