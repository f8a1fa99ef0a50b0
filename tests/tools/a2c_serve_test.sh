#!/usr/bin/env bash
# A2C on the 5x5 grid served over the pipe protocol (rlshape-sim serve) gives the in-process run's
# scores (every column but the seconds) and checkpoint bytes: its actors' save and restore go
# through the protocol. Usage: a2c_serve_test.sh SIM DIR
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
flags=(--algo a2c --actors 4 --epochs 2 --steps-per-epoch 200 --p-epochs 5 --quiet)
"$sim" train --grid 5 "${flags[@]}" --out "$dir/in-process"
"$sim" train --task external --env-cmd "$sim serve --task grid --grid 5" "${flags[@]}" \
  --out "$dir/served"
cmp "$dir/in-process/checkpoint" "$dir/served/checkpoint" || { echo "checkpoints differ"; exit 1; }
diff <(cut -d, -f1-12 "$dir/in-process/scores.csv") <(cut -d, -f1-12 "$dir/served/scores.csv") ||
  { echo "scores differ"; exit 1; }
echo "a2c through serve: ok"
