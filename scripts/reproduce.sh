#!/usr/bin/env bash
# Runs the paper's figures 3-6 at this project's reduced budget (see REPRODUCTION.md) and copies each
# run's small result files (scores.csv, summary.json; never checkpoints) into results/short/.
# Usage: scripts/reproduce.sh WORK_DIR [GRID...]   (default grids: 5 15). Unfinished runs resume.
# FIGS="fig4 fig6" picks figures and their order (default: fig4 fig3 fig5 fig6); JOBS=N runs at a
# time (default 2); SIM=path uses another rlshape-sim binary.
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:?usage: scripts/reproduce.sh WORK_DIR [GRID...]}
shift
grids=("${@:-5}")
[ $# -eq 0 ] && grids=(5 15)
sim=${SIM:-build/release/tools/sim/rlshape-sim}
[ -x "$sim" ] || { cmake --preset release >/dev/null && cmake --build --preset release --target rlshape-sim; }
# The budget: 15 epochs of 1,000 steps, epsilon decayed over 10,000 steps (the paper: 1,000 epochs of
# 2,500 steps, decay over 100,000), 3 seeds. Everything else is the paper's default.
budget=(--seeds 3 --epochs 15 --steps-per-epoch 1000 --eps-decay-steps 10000)
# Figures outermost, so that each figure has every grid before the next figure starts.
read -r -a figs <<<"${FIGS:-fig4 fig3 fig5 fig6}"
for fig in "${figs[@]}"; do
  for grid in "${grids[@]}"; do
    dir="$work/${fig}-${grid}x${grid}"
    "$sim" experiment "$fig" --grid "$grid" "${budget[@]}" --jobs "${JOBS:-2}" --out "$dir"
    dest="results/short/${fig}-${grid}x${grid}"
    mkdir -p "$dest"
    cp "$dir/experiment.txt" "$dir/$fig.csv" "$dir/$fig.svg" "$dest/"
    for run in "$dir"/*/seed*/; do
      [ -f "$run/summary.json" ] || continue
      rel=${run#"$dir"/}
      mkdir -p "$dest/$rel"
      cp "$run/scores.csv" "$run/summary.json" "$run/args" "$dest/$rel"
    done
  done
done
