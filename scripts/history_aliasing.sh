#!/usr/bin/env bash
# How far a frame history tells the first-person states apart with plain walls (BEYOND.md, "A
# frame history on plain walls"): for each map, `rlshape-sim aliasing` at K = 1, 2, 4 and 8 (the
# stacks along the teacher's routes from every state and along a random walk), and P's agreement
# with the teacher's recorded actions at each K (a run that trains P and one step, P's figures
# read from its summary.json). Writes results/beyond/plain-walls-history.md; a few minutes.
#
# Usage: scripts/history_aliasing.sh WORK_DIR   (SIM, MAPS="rooms3 rooms5", RESULTS as beyond.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:?usage: scripts/history_aliasing.sh WORK_DIR}
case "$(realpath -m "$work")/" in
  "$(pwd -P)"/*) echo "history_aliasing.sh: WORK_DIR must be outside the repository" >&2; exit 2 ;;
esac
sim=${SIM:-build/release/tools/sim/rlshape-sim}
results=${RESULTS:-results/beyond}
maps=${MAPS:-rooms3 rooms5}
mkdir -p "$work" "$results"
out="$results/plain-walls-history.md"
{
  echo "# A frame history on plain walls: what K frames tell apart"
  echo
  echo "Made by \`scripts/history_aliasing.sh\` with \`rlshape-sim aliasing --task first-person --map M --wall-tags off\`."
  for map in $maps; do
    echo
    echo "## $map"
    echo
    "$sim" aliasing --task first-person --map "$map" --wall-tags off --history 1,2,4,8
    echo
    echo "| K | P's agreement with the teacher's actions | P's loss |"
    echo "| --- | ---: | ---: |"
    for k in 1 2 4 8; do
      run="$work/p-$map-h$k"
      if [ ! -f "$run/summary.json" ]; then
        rm -rf "$run"
        "$sim" train --task first-person --map "$map" --wall-tags off --history "$k" \
          --epochs 1 --steps-per-epoch 1 --replay-capacity 1000 --out "$run" --quiet
      fi
      python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); print("| %s | %.1f%% | %.4f |" % (sys.argv[2], 100*s["p_teacher_agreement"], s["p_final_loss"]))' \
        "$run/summary.json" "$k"
    done
  done
} > "$out"
echo "history_aliasing.sh: $out"
