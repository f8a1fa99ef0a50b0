#!/usr/bin/env bash
# Builds the release preset and runs the main job: a short 5x5 training run with reward shaping,
# written to ./rlshape-demo/ (scores.csv, summary.json, checkpoint).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release --target rlshape-sim
out=rlshape-demo
if [ -e "$out" ]; then
  echo "demo: $out exists; move it away or delete it to run the demo again" >&2
  exit 2
fi
exec build/release/tools/sim/rlshape-sim train --grid 5 --shaping on --epochs 12 \
  --steps-per-epoch 1000 --eps-decay-steps 4000 --replay-start 200 --threads "$(nproc)" --out "$out"
