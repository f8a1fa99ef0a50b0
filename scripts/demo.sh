#!/usr/bin/env bash
# Builds the release preset and runs the main job, `rlshape-sim demo`: shaped and plain DQN on the
# 5x5 grid, 3 seeds each (min-max bands in the plot, a per-curve table at the end), a few minutes
# on 2 cores (README.md gives the times); results in ./rlshape-demo/ (runs already finished there
# are reused).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release --target rlshape-sim
exec build/release/tools/sim/rlshape-sim demo "$@"
