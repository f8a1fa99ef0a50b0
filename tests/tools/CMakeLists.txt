# Tests of the tool programs (tools label): their library pieces as GoogleTest, and the command
# lines themselves through run_cli.cmake.

# rlshape-bench: every case once and the JSON keys (no assertion on time).
if(TARGET rlshape-bench)
  add_test(NAME bench.smoke
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:rlshape-bench>
                   "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   -DJSON=${CMAKE_CURRENT_BINARY_DIR}/bench_smoke.json
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.cmake)
  set_tests_properties(bench.smoke PROPERTIES LABELS tools TIMEOUT 600)
endif()

# Calibrated int8 export: GPTQ rounding and the whole calibration checked through the runtime.
if(TARGET rls_tools_common)
  rls_add_test(tools_calibration_tests LABEL tools TIMEOUT 900 SOURCES int8_calibration_test.cc
    LIBS rls_tools_common rls_models rls_env)
  # tools/common's file helpers and the run directory's names and lock.
  rls_add_test(tools_common_tests LABEL tools SOURCES tools_common_test.cc LIBS rls_tools_common)
  # The task registry, and the example task of docs/DESIGN.md "Adding a task" added in one file.
  rls_add_test(task_registry_tests LABEL tools SOURCES task_registry_test.cc corridor_task.cc
    LIBS rls_tools_common rls_models rls_env)
  # The file layer's fault hook (runtime/host/io_faults.h) and the writers and readers it guards.
  rls_add_test(io_faults_tests LABEL tools SOURCES io_faults_unit_test.cc LIBS rls_tools_common)
endif()

if(NOT TARGET rlshape-sim)
  return()
endif()

# The image writer and the sheets are compiled straight from tools/sim and tools/common, so the
# test needs neither the program nor the library.
# One ctest entry for the whole binary so it can carry both labels: the issue that asked for the
# PNG check counts it with the env tests.
add_executable(sim_image_tests
  image_io_test.cc
  grid_sheet_test.cc
  map_sheets_test.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/image_io.cc
  ${PROJECT_SOURCE_DIR}/tools/common/grid_sheet.cc
  ${PROJECT_SOURCE_DIR}/tools/common/first_person_sheet.cc
  $<TARGET_OBJECTS:rls_heap_guard>)
target_link_libraries(sim_image_tests PRIVATE rls_env rls_host rls_runtime GTest::gtest
                      rls_test_main)
target_include_directories(sim_image_tests PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(sim_image_tests)
add_test(NAME sim_image_tests COMMAND sim_image_tests)
set_tests_properties(sim_image_tests PROPERTIES LABELS "tools;env" TIMEOUT 120)

set(RLS_CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
file(MAKE_DIRECTORY ${RLS_CLI_OUT})

# rls_cli_test(<name> EXIT <code> ARGS <"argument string"> [PROGRAM <target>] [STDOUT <regex>]
#              [STDERR <regex>] [ONE_LINE_ERROR] [FILE <path> [SIZE <bytes>]] [ENV <VAR=value>]
#              [FIXTURES <required...>] [SETUP <fixture>] [TIMEOUT <s>])
# One command line of a tool program (default rlshape-sim) checked by run_cli.cmake; ctest name
# cli.<name>, label tools. ENV sets one environment variable for the program.
function(rls_cli_test name)
  cmake_parse_arguments(ARG "ONE_LINE_ERROR"
                        "PROGRAM;EXIT;ARGS;STDOUT;STDERR;FILE;SIZE;SETUP;TIMEOUT;ENV" "FIXTURES"
                        ${ARGN})
  if(NOT ARG_PROGRAM)
    set(ARG_PROGRAM rlshape-sim)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(defines -DPROGRAM=$<TARGET_FILE:${ARG_PROGRAM}> "-DARGS=${ARG_ARGS}"
              -DEXPECT_EXIT=${ARG_EXIT})
  if(ARG_STDOUT)
    list(APPEND defines "-DSTDOUT_REGEX=${ARG_STDOUT}")
  endif()
  if(ARG_STDERR)
    list(APPEND defines "-DSTDERR_REGEX=${ARG_STDERR}")
  endif()
  if(ARG_ONE_LINE_ERROR)
    list(APPEND defines -DONE_LINE_ERROR=1)
  endif()
  if(ARG_FILE)
    list(APPEND defines "-DEXPECT_FILE=${ARG_FILE}" "-DREMOVE=${ARG_FILE}")
  endif()
  if(ARG_SIZE)
    list(APPEND defines -DEXPECT_SIZE=${ARG_SIZE})
  endif()
  set(env_prefix "")
  if(ARG_ENV)
    set(env_prefix ${CMAKE_COMMAND} -E env ${ARG_ENV})
  endif()
  add_test(NAME cli.${name}
           COMMAND ${env_prefix} ${CMAKE_COMMAND} ${defines}
                   -P ${PROJECT_SOURCE_DIR}/tests/tools/run_cli.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS tools TIMEOUT ${ARG_TIMEOUT})
  if(ARG_FIXTURES)
    set_tests_properties(cli.${name} PROPERTIES FIXTURES_REQUIRED "${ARG_FIXTURES}")
  endif()
  if(ARG_SETUP)
    set_tests_properties(cli.${name} PROPERTIES FIXTURES_SETUP ${ARG_SETUP})
  endif()
endfunction()

# Successful renders. Sizes: PGM = 13-byte header + 84*84; PNG = signature, IHDR, one IDAT of
# stored blocks (5 bytes each per 65,535 raw bytes, plus zlib's 2 + 4), IEND.
rls_cli_test(render.help EXIT 0 ARGS "render --help" STDOUT "usage: rlshape-sim render")
rls_cli_test(render.cell_pgm EXIT 0 ARGS "render --grid 5 --cell 20 --out ${RLS_CLI_OUT}/cell20.pgm"
             STDOUT "cell 20 = \\(x 3, y 4\\)" FILE ${RLS_CLI_OUT}/cell20.pgm SIZE 7069)
rls_cli_test(render.cell_png EXIT 0 ARGS "render --grid=5 --cell=20 --out=${RLS_CLI_OUT}/cell20.png"
             FILE ${RLS_CLI_OUT}/cell20.png SIZE 7208)
rls_cli_test(render.goal_30 EXIT 0 ARGS "render --grid 30 --cell 870 --out ${RLS_CLI_OUT}/cell870.png"
             FILE ${RLS_CLI_OUT}/cell870.png SIZE 7208)
rls_cli_test(render.largest_number EXIT 0
             ARGS "render --grid 1000 --cell 1000000 --out ${RLS_CLI_OUT}/cell1000000.png"
             FILE ${RLS_CLI_OUT}/cell1000000.png SIZE 7208)
rls_cli_test(render.canvas EXIT 0
             ARGS "render --grid 5 --cell 7 --canvas --out ${RLS_CLI_OUT}/canvas7.pgm"
             FILE ${RLS_CLI_OUT}/canvas7.pgm SIZE 10814)
rls_cli_test(render.sheet_5 EXIT 0 ARGS "render --grid 5 --sheet --out ${RLS_CLI_OUT}/sheet5.png"
             STDOUT "438x438 RGB" FILE ${RLS_CLI_OUT}/sheet5.png SIZE 576078)

# Bad usage: exit 2 and one line naming the flag and what it allows.
rls_cli_test(render.cell_zero EXIT 2 ONE_LINE_ERROR STDERR "--cell .*1\\.\\.25"
             ARGS "render --grid 5 --cell 0 --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.cell_past_end EXIT 2 ONE_LINE_ERROR STDERR "--cell .*1\\.\\.25"
             ARGS "render --grid 5 --cell 26 --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.cell_not_a_number EXIT 2 ONE_LINE_ERROR STDERR "--cell"
             ARGS "render --grid 5 --cell 2x --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.grid_too_small EXIT 2 ONE_LINE_ERROR STDERR "--grid .*2\\.\\.1000"
             ARGS "render --grid 1 --cell 1 --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.grid_too_large EXIT 2 ONE_LINE_ERROR STDERR "--grid .*2\\.\\.1000"
             ARGS "render --grid 1001 --cell 1 --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.grid_missing_value EXIT 2 ONE_LINE_ERROR STDERR "--grid needs a value"
             ARGS "render --cell 1 --out ${RLS_CLI_OUT}/x.pgm --grid")
rls_cli_test(render.unknown_flag EXIT 2 ONE_LINE_ERROR STDERR "--colour"
             ARGS "render --grid 5 --cell 1 --colour red --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.no_out EXIT 2 ONE_LINE_ERROR STDERR "--out" ARGS "render --grid 5 --cell 1")
rls_cli_test(render.cell_and_sheet EXIT 2 ONE_LINE_ERROR STDERR "--cell K or --sheet"
             ARGS "render --grid 5 --cell 1 --sheet --out ${RLS_CLI_OUT}/x.png")
rls_cli_test(render.neither EXIT 2 ONE_LINE_ERROR STDERR "--cell K or --sheet"
             ARGS "render --grid 5 --out ${RLS_CLI_OUT}/x.png")
rls_cli_test(render.sheet_not_png EXIT 2 ONE_LINE_ERROR STDERR "--out must end in .png"
             ARGS "render --grid 5 --sheet --out ${RLS_CLI_OUT}/x.pgm")
rls_cli_test(render.sheet_too_large EXIT 2 ONE_LINE_ERROR STDERR "--grid .*2\\.\\.81"
             ARGS "render --grid 83 --sheet --out ${RLS_CLI_OUT}/x.png")

# Runtime failure: exit 1 naming the path.
rls_cli_test(render.unwritable_out EXIT 1 STDERR "/nonexistent-rls-dir/x.pgm"
             ARGS "render --grid 5 --cell 1 --out /nonexistent-rls-dir/x.pgm")

# rlshape-sim train/plan/experiment: every flag's bad value is a one-line error naming the flag,
# exit 2. Each entry: "flag|bad value".
set(rls_bad_train_values
    "grid|1" "grid|1001" "grid|abc" "shaping|maybe" "target-update|0" "target-update|often"
    "adaptive-rule|max" "adaptive-threshold|-1" "eps-start|1.5" "eps-end|-0.1"
    "eps-decay-steps|0" "epochs|0" "steps-per-epoch|0" "test-steps|0" "seed|-1" "threads|0"
    "threads|65" "replay-capacity|0" "replay-start|0" "train-every|0" "batch|0" "batch|257"
    "gamma|2" "lr|0" "optimizer|sgd" "init-q-from-p|yes" "demo-episodes|0" "p-epochs|0"
    "kernels|fast" "history|0" "history|9" "history|four")
foreach(entry ${rls_bad_train_values})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 flag)
  list(GET parts 1 value)
  string(MAKE_C_IDENTIFIER "${flag}_${value}" id)
  rls_cli_test(train.bad.${id} EXIT 2 ONE_LINE_ERROR STDERR "--${flag}"
               ARGS "train --${flag} ${value} --out ${RLS_CLI_OUT}/never")
  rls_cli_test(plan.bad.${id} EXIT 2 ONE_LINE_ERROR STDERR "--${flag}" ARGS "plan --${flag} ${value}")
endforeach()
# --algo a2c: its flags' bad values, and a flag of the other algorithm, refused in one line
# naming the flag, exit 2, nothing written; a short run writes its folder with no heap after
# startup.
set(rls_bad_a2c_values "algo|ppo" "actors|0" "actors|257" "rollout|0" "rollout|257"
    "value-coef|-1" "entropy-coef|-0.5" "max-grad-norm|-1" "advantage-norm|maybe")
foreach(entry ${rls_bad_a2c_values})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 flag)
  list(GET parts 1 value)
  string(MAKE_C_IDENTIFIER "${flag}_${value}" id)
  rls_cli_test(train.a2c_bad.${id} EXIT 2 ONE_LINE_ERROR STDERR "--${flag}"
               ARGS "train --algo a2c --${flag} ${value} --out ${RLS_CLI_OUT}/never")
endforeach()
foreach(flag target-update eps-start replay-capacity batch train-every init-q-from-p)
  rls_cli_test(train.a2c_refuses_dqn_flag.${flag} EXIT 2 ONE_LINE_ERROR
               STDERR "--${flag} is for --algo dqn; this run is --algo a2c"
               ARGS "train --algo a2c --${flag} 1 --out ${RLS_CLI_OUT}/never")
endforeach()
foreach(flag actors rollout entropy-coef)
  rls_cli_test(train.dqn_refuses_a2c_flag.${flag} EXIT 2 ONE_LINE_ERROR
               STDERR "--${flag} is for --algo a2c or a3c; this run is --algo dqn"
               ARGS "train --${flag} 2 --out ${RLS_CLI_OUT}/never")
endforeach()
# --algo a3c: the learners bounded (1..64), its own pool refused (its threads are the learners),
# DQN's flags refused, one task per learner in the plan; a short run of two learner threads
# writes its folder naming a3c with no heap after startup (also under ThreadSanitizer).
foreach(entry "actors|0" "actors|65" "rollout|0" "threads|2")
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 flag)
  list(GET parts 1 value)
  string(MAKE_C_IDENTIFIER "${flag}_${value}" id)
  rls_cli_test(train.a3c_bad.${id} EXIT 2 ONE_LINE_ERROR STDERR "--${flag}"
               ARGS "train --algo a3c --${flag} ${value} --out ${RLS_CLI_OUT}/never")
endforeach()
foreach(flag target-update replay-capacity)
  rls_cli_test(train.a3c_refuses_dqn_flag.${flag} EXIT 2 ONE_LINE_ERROR
               STDERR "--${flag} is for --algo dqn; this run is --algo a3c"
               ARGS "train --algo a3c --${flag} 1 --out ${RLS_CLI_OUT}/never")
endforeach()
rls_cli_test(plan.a3c EXIT 0 ARGS "plan --algo a3c --grid 5 --actors 2"
             STDOUT "a3c, shaping on, 2 learner threads, rollouts of 5.*learner.ac.gradients.*shared.optimizer.state.*a3c.learners.*a3c.learner_tasks")
add_test(NAME cli.train.a3c_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RLS_CLI_OUT}/a3c-run)
set_tests_properties(cli.train.a3c_clean PROPERTIES LABELS tools FIXTURES_SETUP a3c_clean)
rls_cli_test(train.a3c_run EXIT 0 FIXTURES a3c_clean TIMEOUT 600
             ARGS "train --algo a3c --grid 5 --actors 2 --epochs 2 --steps-per-epoch 60 --p-epochs 2 --out ${RLS_CLI_OUT}/a3c-run"
             STDOUT "a3c with 2 learner threads.*not bit-reproducible.*locks: [0-9]+ taken.*done: score [0-9]+ \\(sampled [0-9]+\\) after 2 epochs; 0 heap allocations after startup")
rls_cli_test(plan.a2c EXIT 0 ARGS "plan --algo a2c --grid 5 --actors 4"
             STDOUT "a2c, shaping on, 4 actors, rollouts of 5.*ac.optimizer.state.*p_train")
add_test(NAME cli.train.a2c_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RLS_CLI_OUT}/a2c-run)
set_tests_properties(cli.train.a2c_clean PROPERTIES LABELS tools FIXTURES_SETUP a2c_clean)
rls_cli_test(train.a2c_run EXIT 0 FIXTURES a2c_clean
             ARGS "train --algo a2c --grid 5 --actors 4 --epochs 2 --steps-per-epoch 100 --p-epochs 5 --out ${RLS_CLI_OUT}/a2c-run"
             STDOUT "a2c with 4 actors.*done: score [0-9]+ \\(sampled [0-9]+\\) after 2 epochs; 0 heap allocations after startup")
# --kernels and RLS_KERNELS (tools/common/kernel_choice): a bad name is one line naming the flag or
# the variable, exit 2, in every program that takes them; a path this CPU lacks likewise.
rls_cli_test(train.kernels_env_bad EXIT 2 ONE_LINE_ERROR ENV RLS_KERNELS=fast
             STDERR "RLS_KERNELS 'fast' is not one of avx512, avx2, scalar, neon\n"
             ARGS "train --grid 5 --out ${RLS_CLI_OUT}/never")
rls_cli_test(plan.kernels_env_bad EXIT 2 ONE_LINE_ERROR ENV RLS_KERNELS=fast STDERR "RLS_KERNELS"
             ARGS "plan --grid 5")
rls_cli_test(experiment.kernels_passed_through EXIT 0
             ARGS "experiment fig4 --grid 5 --seeds 1 --epochs 1 --kernels scalar --emit-commands --out ${RLS_CLI_OUT}/kernels_passed_through"
             STDOUT "train --grid 5 --epochs 1 .*--kernels scalar .*shaping/seed1")
rls_cli_test(experiment.kernels_bad EXIT 2 ONE_LINE_ERROR STDERR "--kernels 'fast'"
             ARGS "experiment fig4 --kernels fast --out ${RLS_CLI_OUT}/never")
# --history K: a run of one K does not resume as another, in either direction, by the field's
# name; the aliasing measure refuses a bad list; the bench's K is range-checked.
set(history_runs ${RLS_CLI_OUT}/history-runs)
add_test(NAME cli.train.history_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${history_runs}-four
                                                 ${history_runs}-one)
set_tests_properties(cli.train.history_clean PROPERTIES LABELS tools FIXTURES_SETUP history_clean)
set(history_tiny "--grid 5 --epochs 1 --steps-per-epoch 50 --replay-start 20 --quiet")
rls_cli_test(train.history4_run EXIT 0 FIXTURES history_clean SETUP history4_run
             ARGS "train ${history_tiny} --history 4 --out ${history_runs}-four")
rls_cli_test(train.history1_run EXIT 0 FIXTURES history_clean SETUP history1_run
             ARGS "train ${history_tiny} --out ${history_runs}-one")
rls_cli_test(train.resume_other_history EXIT 1 ONE_LINE_ERROR FIXTURES history4_run
             STDERR "checkpoint: history is 4 in the file but 2 in this run"
             ARGS "train --history 2 --epochs 2 --resume --out ${history_runs}-four")
rls_cli_test(train.resume_one_frame_as_four EXIT 1 ONE_LINE_ERROR FIXTURES history1_run
             STDERR "checkpoint: field 21 is 'grid_size', expected 'history'"
             ARGS "train --history 4 --epochs 2 --resume --out ${history_runs}-one")
rls_cli_test(aliasing.bad_history EXIT 2 ONE_LINE_ERROR STDERR "--history"
             ARGS "aliasing --grid 5 --history 1,9")
# The grid names every state in one frame: no stack is shared at any K (85 route visits from the
# 24 cells that are not the goal; 74 distinct 4-frame stacks along them).
rls_cli_test(aliasing.grid EXIT 0 ARGS "aliasing --grid 5 --history 1,4 --walk-steps 1000"
             STDOUT "\\| 4 \\| 85 \\| 74 \\| 0 \\(0\\.0%\\) \\| 0 \\(0\\.0%\\) \\|")
if(TARGET rlshape-bench)
  rls_cli_test(bench.history_bad EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-bench STDERR "--history"
               ARGS "--history 9")
  rls_cli_test(bench.kernels_bad EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-bench
               STDERR "rlshape-bench: --kernels 'fast' is not one of" ARGS "--kernels fast")
  rls_cli_test(bench.kernels_env_bad EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-bench ENV RLS_KERNELS=x
               STDERR "rlshape-bench: RLS_KERNELS 'x' is not one of" ARGS "--cases fma")
  rls_cli_test(bench.kernels_missing_value EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-bench
               STDERR "--kernels needs a value" ARGS "--kernels")
endif()
rls_cli_test(export.kernels_bad EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-export
             STDERR "rlshape-export: --kernels 'fast' is not one of"
             ARGS "--from ${RLS_CLI_OUT}/never --net q --out ${RLS_CLI_OUT}/x.rlsw --kernels fast")
rls_cli_test(export.kernels_env_bad EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-export ENV RLS_KERNELS=x
             STDERR "rlshape-export: RLS_KERNELS 'x' is not one of"
             ARGS "--from ${RLS_CLI_OUT}/never --net q --out ${RLS_CLI_OUT}/x.rlsw")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  rls_cli_test(train.kernels_unavailable EXIT 2 ONE_LINE_ERROR
               STDERR "--kernels neon is not available on this CPU or build"
               ARGS "train --kernels neon --out ${RLS_CLI_OUT}/never")
  # A forced path is the run's path, and --resume keeps it (the saved arguments carry it); the
  # flag wins over RLS_KERNELS.
  set(kernels_run ${RLS_CLI_OUT}/kernels-run)
  add_test(NAME cli.train.kernels_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${kernels_run}
                                                  ${kernels_run}-env)
  set_tests_properties(cli.train.kernels_clean PROPERTIES LABELS tools FIXTURES_SETUP kernels_clean)
  set(tiny_run "--grid 3 --shaping off --epochs 1 --steps-per-epoch 5 --test-steps 3")
  rls_cli_test(train.kernels_forced EXIT 0 ENV RLS_KERNELS=avx2 FIXTURES kernels_clean
               SETUP kernels_run STDOUT "kernels scalar, 1 thread"
               ARGS "train ${tiny_run} --kernels scalar --out ${kernels_run}")
  rls_cli_test(train.kernels_kept_on_resume EXIT 0 ENV RLS_KERNELS=avx2 FIXTURES kernels_run
               STDOUT "kernels scalar, 1 thread" ARGS "train --resume --epochs 2 --out ${kernels_run}")
  rls_cli_test(train.kernels_env EXIT 0 ENV RLS_KERNELS=scalar FIXTURES kernels_clean
               STDOUT "kernels scalar, 1 thread"
               ARGS "train ${tiny_run} --out ${kernels_run}-env")
endif()
rls_cli_test(train.unknown_flag EXIT 2 ONE_LINE_ERROR STDERR "--bogus" ARGS "train --bogus 1")
rls_cli_test(train.missing_value EXIT 2 ONE_LINE_ERROR STDERR "--grid" ARGS "train --out x --grid")
rls_cli_test(train.missing_out EXIT 2 ONE_LINE_ERROR STDERR "--out" ARGS "train --grid 5")
rls_cli_test(train.rule_needs_adaptive EXIT 2 ONE_LINE_ERROR STDERR "--adaptive-rule"
             ARGS "train --target-update 500 --adaptive-rule code --out ${RLS_CLI_OUT}/never")
rls_cli_test(train.resume_without_checkpoint EXIT 2 ONE_LINE_ERROR STDERR "no checkpoint"
             ARGS "train --resume --out ${RLS_CLI_OUT}/no-such-run")
rls_cli_test(train.help EXIT 0 ARGS "train --help" STDOUT "--adaptive-rule sum\\|code\\|mean")
rls_cli_test(plan.prints_blocks EXIT 0 ARGS "plan --grid 15"
             STDOUT "replay.frames.*1,587,600.*total \\(with alignment\\)")
rls_cli_test(sim.unknown_command EXIT 2 ARGS "fly" STDERR "unknown command 'fly'")
rls_cli_test(sim.no_command EXIT 2 ARGS "" STDERR "usage: rlshape-sim")
rls_cli_test(experiment.unknown_figure EXIT 2 ONE_LINE_ERROR STDERR "unknown figure 'fig9'"
             ARGS "experiment fig9 --out ${RLS_CLI_OUT}/never")
rls_cli_test(experiment.bad_seeds EXIT 2 ONE_LINE_ERROR STDERR "--seeds"
             ARGS "experiment fig4 --seeds 0 --out ${RLS_CLI_OUT}/never")
rls_cli_test(experiment.bad_pass_through EXIT 2 ONE_LINE_ERROR STDERR "--gamma"
             ARGS "experiment fig4 --gamma 7 --out ${RLS_CLI_OUT}/never")
rls_cli_test(experiment.curve_flag_refused EXIT 2 ONE_LINE_ERROR STDERR "--shaping"
             ARGS "experiment fig4 --shaping on --out ${RLS_CLI_OUT}/never")
rls_cli_test(experiment.overview_not_an_experiment EXIT 2 ONE_LINE_ERROR STDERR "experiment.txt"
             ARGS "experiment overview ${RLS_CLI_OUT} --out ${RLS_CLI_OUT}/never.svg")
rls_cli_test(experiment.overview_needs_out EXIT 2 ONE_LINE_ERROR STDERR "--out is required"
             ARGS "experiment overview ${RLS_CLI_OUT}")
rls_cli_test(experiment.overview_svg_only EXIT 2 ONE_LINE_ERROR STDERR "--out must end in .svg"
             ARGS "experiment overview ${RLS_CLI_OUT} --out ${RLS_CLI_OUT}/x.png")
rls_cli_test(experiment.emit_both EXIT 2 ONE_LINE_ERROR STDERR "--emit-slurm"
             ARGS "experiment fig4 --emit-commands --emit-slurm x.sbatch --out ${RLS_CLI_OUT}/never")
rls_cli_test(experiment.collect_not_an_experiment EXIT 2 ONE_LINE_ERROR STDERR "experiment.txt"
             ARGS "experiment collect ${RLS_CLI_OUT}")
rls_cli_test(experiment.emit_commands EXIT 0
             ARGS "experiment fig3 --grid 5 --seeds 2 --epochs 3 --emit-commands --out ${RLS_CLI_OUT}/e"
             STDOUT "train --grid 5 --epochs 3 .*static-100/seed2")

# Recorded demonstrations (issue 26): record's bad flags, then whole runs: bad folders refused
# before the run folder exists, the recording trains exactly as the teacher does, and NumPy
# reads record's files and writes files train reads (fails without a python3 that has numpy).
rls_cli_test(record.help EXIT 0 ARGS "record --help" STDOUT "--episodes E")
rls_cli_test(record.bad_episodes EXIT 2 ONE_LINE_ERROR STDERR "--episodes .*1\\.\\.1000"
             ARGS "record --episodes 0 --out ${RLS_CLI_OUT}/never")
rls_cli_test(record.bad_grid EXIT 2 ONE_LINE_ERROR STDERR "--grid .*2\\.\\.1000"
             ARGS "record --grid 1 --out ${RLS_CLI_OUT}/never")
rls_cli_test(record.missing_out EXIT 2 ONE_LINE_ERROR STDERR "--out DIR is required"
             ARGS "record --grid 5")
rls_cli_test(train.help_demos EXIT 0 ARGS "train --help" STDOUT "--demos DIR")
add_test(NAME cli.demos.refused
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demos_refused_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/demos-refused)
add_test(NAME cli.demos.teacher_equivalence
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demos_teacher_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/demos-teacher)
add_test(NAME cli.demos.numpy
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demos_numpy_test.sh $<TARGET_FILE:rlshape-sim>
                 ${CMAKE_CURRENT_SOURCE_DIR}/demos_numpy.py ${RLS_CLI_OUT}/demos-numpy)
set_tests_properties(cli.demos.refused cli.demos.teacher_equivalence cli.demos.numpy
                     PROPERTIES LABELS tools TIMEOUT 600)

# Tasks and maps from the command line: every bad map refused by every command that takes one,
# and a hand-written map trained, resumed, reused, exported and evaluated on both new tasks.
add_test(NAME cli.maps.refused
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/maps_refused_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/maps-refused)
add_test(NAME cli.maps.train
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/maps_train_test.sh $<TARGET_FILE:rlshape-sim>
                 $<TARGET_FILE:rlshape-export> ${RLS_CLI_OUT}/maps-train)
set_tests_properties(cli.maps.refused cli.maps.train PROPERTIES LABELS tools TIMEOUT 600)
rls_cli_test(maze.help EXIT 0 ARGS "maze --help" STDOUT "--size WxH")
rls_cli_test(train.help_maps EXIT 0 ARGS "train --help" STDOUT "rooms3 +7x7: a 3x3-cell perfect maze")

# Whole runs: a tiny experiment's CSV and SVG, and a run stopped by SIGINT then resumed.
add_test(NAME cli.experiment.tiny
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiment_tiny_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/experiment-tiny)
add_test(NAME cli.experiment.algorithms
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiment_algorithms_test.sh
                 $<TARGET_FILE:rlshape-sim> ${RLS_CLI_OUT}/experiment-algorithms)
add_test(NAME cli.train.sigint_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_resume_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/resume)
# The same at a history of 4 frames on plain walls: a checkpoint taken mid-episode restores the
# stack the agent is in, and the resumed run is bit-identical and heap-free too.
add_test(NAME cli.train.sigint_resume_history4
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_resume_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/resume-history4 --task first-person --map rooms3 --wall-tags off
                 --history 4)
# A2C stopped mid-rollout by SIGINT and resumed: bit-identical; a changed --actors refused.
add_test(NAME cli.train.a2c_sigint_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/a2c_resume_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/a2c-resume)
# A3C resumed from its checkpoint (not bit-identical, so counts and files, not bits); a changed
# --actors or --algo refused with the checkpoint untouched.
add_test(NAME cli.train.a3c_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/a3c_resume_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/a3c-resume)
set_tests_properties(cli.train.a3c_resume PROPERTIES LABELS tools TIMEOUT 300)
# A3C runs exported and evaluated: one learner's pi and P byte for byte A2C's one actor's,
# eval --from the exported pi, a threaded run in every form, --net q and a cut checkpoint refused.
add_test(NAME cli.export.a3c_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/a3c_export_test.sh $<TARGET_FILE:rlshape-sim>
                 $<TARGET_FILE:rlshape-export> ${RLS_CLI_OUT}/a3c-export)
set_tests_properties(cli.export.a3c_run PROPERTIES LABELS tools TIMEOUT 600)
# A3C learns the 5x5 grid.
add_test(NAME cli.train.a3c_learns_5x5
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/a3c_learning_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/a3c-learning)
set_tests_properties(cli.train.a3c_learns_5x5 PROPERTIES LABELS "tools;slow" TIMEOUT 1200)
# A2C learns the 5x5 grid, and its exported policy (f32 and int8) acts as the run did.
add_test(NAME cli.train.a2c_learns_5x5
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/a2c_learning_test.sh $<TARGET_FILE:rlshape-sim>
                 $<TARGET_FILE:rlshape-export> ${RLS_CLI_OUT}/a2c-learning)
set_tests_properties(cli.train.a2c_learns_5x5 PROPERTIES LABELS "tools;slow" TIMEOUT 1200)
# A2C through the pipe protocol: the in-process run's bits.
add_test(NAME cli.train.a2c_through_serve
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/a2c_serve_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/a2c-serve)
set_tests_properties(cli.train.a2c_through_serve PROPERTIES LABELS tools TIMEOUT 300)
add_test(NAME cli.experiment.reuse
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiment_reuse_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/reuse)
# Scale-out (issue 16): the emitted commands through the real GNU parallel, and an emitted sbatch
# array through a single-node Slurm the test starts and stops (skipped, exit 77, only when Slurm
# or munge is not installed; .ci/run installs both).
add_test(NAME cli.scaleout.parallel
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scaleout_parallel_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/scaleout-parallel)
add_test(NAME cli.scaleout.slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scaleout_slurm_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/scaleout-slurm)
# Label slow too: they test the tooling, not memory safety, so the asan preset leaves them out.
set_tests_properties(cli.scaleout.parallel cli.scaleout.slurm PROPERTIES LABELS "tools;slow"
                     TIMEOUT 900)
set_tests_properties(cli.scaleout.slurm PROPERTIES SKIP_RETURN_CODE 77)
# scripts/reproduce_paper.sh (the paper's Figs. 3-6 as one queue) on a tiny budget, in a temporary folder.
add_test(NAME scripts.reproduce_paper_tiny
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_paper_test.sh $<TARGET_FILE:rlshape-sim>)
set_tests_properties(scripts.reproduce_paper_tiny PROPERTIES LABELS "tools;slow" TIMEOUT 900)
add_test(NAME cli.train.resume_heap_free
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_resume_heap_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/resume-heap)
add_test(NAME cli.train.resume_heap_free_history4
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_resume_heap_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/resume-heap-history4 --grid 5 --history 4)
set_tests_properties(cli.experiment.tiny cli.experiment.algorithms cli.train.sigint_resume
                     cli.train.resume_heap_free cli.train.sigint_resume_history4
                     cli.train.resume_heap_free_history4 cli.train.a2c_sigint_resume
                     PROPERTIES LABELS tools TIMEOUT 600)
set_tests_properties(cli.experiment.reuse PROPERTIES LABELS "tools;slow" TIMEOUT 900)
# A short training run of rlshape-sim (label models: it is the training loop, and the emulated
# aarch64 suite, which leaves the tools label out, runs it on NEON).
set(RLS_EXPECT_KERNEL_PATH "")
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(RLS_EXPECT_KERNEL_PATH neon)
endif()
add_test(NAME train.short_run_summary
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:rlshape-sim>
                 "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DOUT=${RLS_CLI_OUT}/short-run
                 -DEXPECT_KERNEL_PATH=${RLS_EXPECT_KERNEL_PATH}
                 -P ${PROJECT_SOURCE_DIR}/cmake/RlsShortTrainingRun.cmake)
set_tests_properties(train.short_run_summary PROPERTIES LABELS models TIMEOUT 600)
add_subdirectory(export)

# An existing non-empty --out is refused and left as it was (the file keeps its contents).
file(WRITE ${RLS_CLI_OUT}/occupied/keep.txt "an earlier run's file\n")
rls_cli_test(train.refuses_non_empty_out EXIT 2 ONE_LINE_ERROR STDERR "is not empty"
             ARGS "train --grid 5 --out ${RLS_CLI_OUT}/occupied")
add_test(NAME cli.train.non_empty_out_untouched
         COMMAND ${CMAKE_COMMAND} -E compare_files ${RLS_CLI_OUT}/occupied/keep.txt
                 ${CMAKE_CURRENT_SOURCE_DIR}/occupied_keep.txt)
set_tests_properties(cli.train.non_empty_out_untouched PROPERTIES LABELS tools
                     DEPENDS cli.train.refuses_non_empty_out)
rls_cli_test(demo.uncreatable_out EXIT 1 ONE_LINE_ERROR STDERR "--out .*cannot create"
             ARGS "demo --out ${RLS_CLI_OUT}/no-such-parent/demo")
# scripts/results_table.py (REPRODUCTION.md's tables) against hand-worked runs.
add_test(NAME scripts.results_table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/results_table_test.sh
                 ${PROJECT_SOURCE_DIR}/scripts/results_table.py)
set_tests_properties(scripts.results_table PROPERTIES LABELS "tools")
# scripts/compare_curves.py (the measures behind the verdicts) against hand-worked runs.
add_test(NAME scripts.compare_curves
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_curves_test.sh
                 ${PROJECT_SOURCE_DIR}/scripts/compare_curves.py)
set_tests_properties(scripts.compare_curves PROPERTIES LABELS "tools")
# Four gaps closed, one test each (the fourth is in export/: --format from --out's extension):
# a resumed run's summary keeps P's report; a completed --demos run reports itself without its
# folder while one still training refuses a missing or changed one; train closes scores.csv on
# every return (traced with strace, skipped without it).
add_test(NAME cli.gaps.resume_p_report
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gaps_resume_p_report_test.sh
                 $<TARGET_FILE:rlshape-sim> ${RLS_CLI_OUT}/gaps-resume-p-report)
add_test(NAME cli.gaps.demos_completed
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gaps_demos_completed_test.sh
                 $<TARGET_FILE:rlshape-sim> ${RLS_CLI_OUT}/gaps-demos-completed)
add_test(NAME cli.gaps.scores_closed
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gaps_scores_closed_test.sh
                 $<TARGET_FILE:rlshape-sim> ${RLS_CLI_OUT}/gaps-scores-closed)
set_tests_properties(cli.gaps.resume_p_report cli.gaps.demos_completed cli.gaps.scores_closed
                     PROPERTIES LABELS tools TIMEOUT 300)
set_tests_properties(cli.gaps.scores_closed PROPERTIES SKIP_RETURN_CODE 77)

# Every I/O failure tried in turn (io_faults_test.py): each open, read, write, fsync, close and
# rename of a short training run failed with EIO (two halves, odd and even N, to run side by side),
# its writes with ENOSPC (every scores.csv row, each atomic file's first and last), the process
# killed at points of its checkpoint writes, a resumed run's operations failed, and the same for
# record, export and experiment collect. A malformed RLS_IO_FAULT is refused before any file.
if(TARGET rlshape-export)
  foreach(mode train-eio-1 train-eio-2 train-enospc train-kill train-resume record export collect)
    add_test(NAME cli.io_faults.${mode}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/io_faults_test.py ${mode}
                     $<TARGET_FILE:rlshape-sim> $<TARGET_FILE:rlshape-export>
                     ${RLS_CLI_OUT}/io-faults)
    set_tests_properties(cli.io_faults.${mode} PROPERTIES LABELS tools TIMEOUT 600)
  endforeach()
  # The training sweeps (about 150 runs) test the file layer, which no kernel path or sanitizer
  # changes: the release preset runs them; the avx2, clang and asan presets leave them out.
  set_tests_properties(cli.io_faults.train-eio-1 cli.io_faults.train-eio-2
                       cli.io_faults.train-enospc cli.io_faults.train-kill
                       cli.io_faults.train-resume PROPERTIES LABELS "tools;io_sweep")
endif()
rls_cli_test(io_faults.malformed EXIT 2 ONE_LINE_ERROR ENV RLS_IO_FAULT=7:EPERM
             STDERR "rlshape-sim: RLS_IO_FAULT: '7:EPERM' is not N:EIO, N:ENOSPC or N:KILL"
             ARGS "train --grid 3 --out ${RLS_CLI_OUT}/never")
rls_cli_test(io_faults.malformed_export EXIT 2 ONE_LINE_ERROR PROGRAM rlshape-export
             ENV RLS_IO_FAULT=0:EIO STDERR "rlshape-export: RLS_IO_FAULT: '0:EIO' is not"
             ARGS "--from ${RLS_CLI_OUT}/never --net q --out ${RLS_CLI_OUT}/x.rlsw")

# The external task and rlshape-sim serve, in a file of their own.
include(${CMAKE_CURRENT_SOURCE_DIR}/external.cmake)

# The longest command-line runs start first when ctest runs tests in parallel: without the cost
# file of an earlier run (a clean clone has none) ctest starts tests in the order they are listed,
# and the last long one would run alone at the end of the stage.
foreach(long cli.train.a3c_learns_5x5 cli.export.a3c_run cli.train.a2c_learns_5x5
        scripts.reproduce_paper_tiny cli.external.faults cli.external.export cli.experiment.reuse)
  if(TEST ${long})
    set_tests_properties(${long} PROPERTIES COST 100)
  endif()
endforeach()
