#!/usr/bin/env bash
# Prints the result tables of REPRODUCTION.md from results/ (the committed small files): the
# short runs in results/fig*/, then the paper's protocol (issue 13) in results/paper/fig*/.
set -euo pipefail
cd "$(dirname "$0")/.."
for dir in results/fig*/ results/paper/fig*/; do
  [ -d "$dir" ] && python3 scripts/results_table.py "$dir"
done
