#!/usr/bin/env bash
# Makes the firmware's weights with the project's own tools, then the table it is checked against:
#   q5x5_int8.rlsw          Q of a short shaped DQN run on the paper's 5x5 grid, exported as int8
#   q5x5_int8_expected.h    what the host's int8 inference makes of it: frame CRCs, greedy actions
#   q5x5_h4_int8.rlsw       the same with --history 4 (rlshape-firmware-h4), 40 epochs
#   q5x5_h4_int8_expected.h its table: frame CRCs, and the greedy actions along the teacher's
#                           route and a seeded random walk (a cell alone is no input at K > 1)
#   fp_rooms3_plain_h4_int8.rlsw          Q of a --history 4 run on the first-person rooms3 with
#                                         plain walls (rlshape-firmware-fp-h4), 20 epochs
#   fp_rooms3_plain_h4_int8_expected.h    its table: the map's text, and each step's state, frame
#                                         CRC and greedy action along the teacher's route (16)
#                                         and a 40-step random walk
# Usage: tools/firmware/weights/regenerate.sh [HOST_BUILD_DIR]   (default build/release)
# The run is seeded, so the same build gives the same bytes; a different kernel path (AVX2 vs
# scalar) may round differently and give another (equally valid) file. Commit both files together:
# the host test firmware.expected_table_is_current and the firmware itself check they agree.
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build/release}
cmake --build "$build" --target rlshape-sim rlshape-export rlshape-firmware-table
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
# The learning test's budget (tests/models/learning_test.cc): 10 epochs of 1,000 steps, epsilon
# decaying over 4,000 steps, learning from 200 transitions on.
"$build/tools/sim/rlshape-sim" train --grid 5 --shaping on --epochs 10 --steps-per-epoch 1000 \
  --eps-decay-steps 4000 --replay-start 200 --replay-capacity 100000 --seed 1 --threads 2 \
  --quiet --out "$run/q5x5"
weights=tools/firmware/weights
"$build/tools/export/rlshape-export" --from "$run/q5x5" --net q --dtype int8 \
  --out "$weights/q5x5_int8.rlsw"
"$build/tools/export/rlshape-export" verify "$weights/q5x5_int8.rlsw"
"$build/tools/firmware/rlshape-firmware-table" "$weights/q5x5_int8.rlsw" \
  --out "$weights/q5x5_int8_expected.h"
tail -n 3 "$run/q5x5/scores.csv"
echo "wrote $weights/q5x5_int8.rlsw and $weights/q5x5_int8_expected.h"
# Four frames of history learn later on this budget: the first success at epoch 11, every test
# from epoch 31 on, so 40 epochs.
"$build/tools/sim/rlshape-sim" train --grid 5 --history 4 --shaping on --epochs 40 \
  --steps-per-epoch 1000 --eps-decay-steps 4000 --replay-start 200 --replay-capacity 100000 \
  --seed 1 --threads 2 --quiet --out "$run/q5x5h4"
"$build/tools/export/rlshape-export" --from "$run/q5x5h4" --net q --dtype int8 \
  --out "$weights/q5x5_h4_int8.rlsw"
"$build/tools/export/rlshape-export" verify "$weights/q5x5_h4_int8.rlsw"
"$build/tools/firmware/rlshape-firmware-table" "$weights/q5x5_h4_int8.rlsw" \
  --out "$weights/q5x5_h4_int8_expected.h"
tail -n 3 "$run/q5x5h4/scores.csv"
echo "wrote $weights/q5x5_h4_int8.rlsw and $weights/q5x5_h4_int8_expected.h"
# The first-person task on rooms3 with plain walls, 4 frames of history, on the same budget for 20
# epochs (one thread: the run as committed). The table's task flags must be the ones
# tools/firmware/CMakeLists.txt's RLS_FIRMWARE_FP_TABLE_ARGS gives its check.
"$build/tools/sim/rlshape-sim" train --task first-person --map rooms3 --wall-tags off --history 4 \
  --shaping on --epochs 20 --steps-per-epoch 1000 --eps-decay-steps 4000 --replay-start 200 \
  --replay-capacity 100000 --seed 1 --threads 1 --quiet --out "$run/fph4"
"$build/tools/export/rlshape-export" --from "$run/fph4" --net q --dtype int8 \
  --out "$weights/fp_rooms3_plain_h4_int8.rlsw"
"$build/tools/export/rlshape-export" verify "$weights/fp_rooms3_plain_h4_int8.rlsw"
"$build/tools/firmware/rlshape-firmware-table" "$weights/fp_rooms3_plain_h4_int8.rlsw" \
  --task first-person --map rooms3 --wall-tags off --walk-steps 40 \
  --out "$weights/fp_rooms3_plain_h4_int8_expected.h"
tail -n 3 "$run/fph4/scores.csv"
echo "wrote $weights/fp_rooms3_plain_h4_int8.rlsw and $weights/fp_rooms3_plain_h4_int8_expected.h"
