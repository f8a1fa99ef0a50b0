#!/usr/bin/env bash
# For each training run given: exports Q as f32 and as int8 (calibrated and nearest rounding) and
# prints, per rounding, how many states' greedy action the int8 file shares with the f32 one and the
# largest |Q_int8 - Q_f32| over every state (rlshape-sim eval --reference).
# Usage: scripts/int8_agreement.sh RUN_DIR...   (build/release must be built)
# STATES=N calibrates on N evenly spaced states only (the rest are then unseen by calibration).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/release}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "run,grid,rounding,agree,states,max_abs_dq${STATES:+ (calibrated on $STATES states)}"
for run in "$@"; do
  grid=$(sed -n "s/^grid=//p" "$run/args" | head -n 1)
  grid=${grid:-5}
  "$bin/tools/export/rlshape-export" --from "$run" --net q --out "$tmp/f32.rlsw" >/dev/null
  for rounding in calibrated nearest; do
    extra=()
    [ "$rounding" = calibrated ] && [ -n "${STATES:-}" ] && extra=(--calibration-states "$STATES")
    "$bin/tools/export/rlshape-export" --from "$run" --net q --dtype int8 --rounding "$rounding" \
      "${extra[@]}" --out "$tmp/int8.rlsw" >/dev/null
    line=$("$bin/tools/sim/rlshape-sim" eval --weights "$tmp/int8.rlsw" --grid "$grid" \
      --reference "$tmp/f32.rlsw" | tail -n 1)
    agree=$(sed -E 's/.*agrees on ([0-9]+) of ([0-9]+) states.*max \|dQ\| ([0-9.e-]+).*/\1,\2,\3/' <<<"$line")
    echo "$run,$grid,$rounding,$agree"
  done
done
