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
#   pi5x5_int8.rlsw         the policy (trunk and logits) of a short shaped A2C run on the 5x5
#                           grid (rlshape-firmware-pi), exported --net pi as int8
#   pi5x5_int8_expected.h   its table (made with --net pi, which the file does not record): frame
#                           CRCs and the greedy action on the logits of every cell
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
# An actor-critic's policy: A2C with shaping on the 5x5 grid at the learning test's budget
# (tests/tools/a2c_learning_test.sh: 15 epochs of 2,500 steps, 16 actors, rollouts of 5, lr
# 0.0003), exported --net pi (the trunk and the logits, the value's row left out). Its greedy test
# from the start reaches the goal (first at epoch 7, 6 of the 15, the last among them) and the
# int8 file's greedy actions are the f32 file's on all 25 cells; followed from every cell, they
# reach the goal from 22 of the 24 others by shortest routes, while (x, y) = (3, 0) and (4, 0)
# send each other right and left. Longer runs were not better on that count: at 20, 25 and 30
# epochs (0, 4) and (1, 4) loop instead, and seeds 2 and 3 at 15 epochs miss 4 and 5 cells. The
# firmware's check needs no perfect agent, only the host's actions. The table's --net pi must be
# RLS_FIRMWARE_PI_TABLE_ARGS in tools/firmware/CMakeLists.txt.
"$build/tools/sim/rlshape-sim" train --algo a2c --grid 5 --shaping on --epochs 15 --seed 1 \
  --threads 2 --quiet --out "$run/pi5x5"
"$build/tools/export/rlshape-export" --from "$run/pi5x5" --net pi --dtype int8 \
  --out "$weights/pi5x5_int8.rlsw"
"$build/tools/export/rlshape-export" verify "$weights/pi5x5_int8.rlsw"
"$build/tools/firmware/rlshape-firmware-table" "$weights/pi5x5_int8.rlsw" --net pi \
  --out "$weights/pi5x5_int8_expected.h"
tail -n 3 "$run/pi5x5/scores.csv"
echo "wrote $weights/pi5x5_int8.rlsw and $weights/pi5x5_int8_expected.h"
