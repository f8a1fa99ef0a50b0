#!/usr/bin/env bash
# Prints the result tables of REPRODUCTION.md from results/ (the committed small files).
set -euo pipefail
cd "$(dirname "$0")/.."
for dir in results/*/; do
  python3 scripts/results_table.py "$dir"
done
