# rlshape-export's command lines (and rlshape-sim eval on its files), label tools. A fixture trains
# a tiny 2x2 run once; the exports, inspect/verify, emit-c and eval run on it. Corrupt inputs come
# from the committed fuzz corpus.
if(NOT TARGET rlshape-export OR NOT TARGET rlshape-sim)
  return()
endif()

set(EXPORT_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
set(EXPORT_RUN ${EXPORT_OUT}/run)
set(CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/weight_file)
set(RUN_CLI ${PROJECT_SOURCE_DIR}/tests/tools/run_cli.cmake)

# rls_export_cli_test(<name> PROGRAM <target> ...): tests/tools' rls_cli_test, named cli.export.<name>
# and given the longer timeout that the training fixture needs.
function(rls_export_cli_test name)
  rls_cli_test(export.${name} TIMEOUT 300 ${ARGN})
endfunction()

# The run: one short epoch on the 2x2 grid with a small replay (a few seconds).
file(MAKE_DIRECTORY ${EXPORT_OUT})
add_test(NAME cli.export.clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${EXPORT_RUN})
set_tests_properties(cli.export.clean PROPERTIES LABELS tools FIXTURES_SETUP export_clean)
rls_export_cli_test(train PROGRAM rlshape-sim EXIT 0 SETUP export_run FIXTURES export_clean
  ARGS "train --grid 2 --epochs 1 --steps-per-epoch 60 --replay-start 10 --replay-capacity 500 --p-epochs 3 --quiet --out ${EXPORT_RUN}"
  FILE ${EXPORT_RUN}/checkpoint)

# Exports. Sizes: f32 = 704 B of header and table + 1,680,036 floats; int8 = the same table, int8
# weights, f32 biases and scales, each region 64-byte aligned (docs/FORMAT.md).
rls_export_cli_test(q_f32 PROGRAM rlshape-export EXIT 0 FIXTURES export_run SETUP export_q32
  ARGS "--from ${EXPORT_RUN} --net q --out ${EXPORT_OUT}/q.rlsw" STDOUT "rlsw f32, 6,720,848 B"
  FILE ${EXPORT_OUT}/q.rlsw SIZE 6720848)
rls_export_cli_test(q_int8 PROGRAM rlshape-export EXIT 0 FIXTURES export_run SETUP export_q8
  ARGS "--from=${EXPORT_RUN} --net=q --dtype=int8 --out=${EXPORT_OUT}/q8.rlsw"
  STDOUT "rlsw int8, 1,685,520 B; calibrated on 4 of 4 states, max \\|Q_int8 - Q_f32\\| on them [0-9.]+ \\(nearest rounding [0-9.]+\\)"
  FILE ${EXPORT_OUT}/q8.rlsw SIZE 1685520)
rls_export_cli_test(q_int8_nearest PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --rounding nearest --out ${EXPORT_OUT}/q8n.rlsw"
  STDOUT "rlsw int8, 1,685,520 B\n$" FILE ${EXPORT_OUT}/q8n.rlsw SIZE 1685520)
rls_export_cli_test(q_int8_some_states PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --calibration-states 2 --out ${EXPORT_OUT}/q8s.rlsw"
  STDOUT "calibrated on 2 of 4 states")
rls_export_cli_test(too_many_states PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --calibration-states 5 --out ${EXPORT_OUT}/q8x.rlsw"
  STDERR "--calibration-states 5: the 2x2 grid has 4 states")
rls_export_cli_test(bad_rounding PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --rounding up --out ${EXPORT_OUT}/x" STDERR "--rounding")
rls_export_cli_test(bad_calibration_states PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --calibration-states 0 --out ${EXPORT_OUT}/x"
  STDERR "--calibration-states")
rls_export_cli_test(rounding_needs_int8 PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --rounding nearest --out ${EXPORT_OUT}/x"
  STDERR "need --dtype int8")
rls_export_cli_test(states_need_calibrated PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --rounding nearest --calibration-states 2 --out ${EXPORT_OUT}/x"
  STDERR "needs --rounding calibrated")
rls_export_cli_test(p_safetensors PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net p --format safetensors --out ${EXPORT_OUT}/p.safetensors"
  STDOUT "safetensors f32" FILE ${EXPORT_OUT}/p.safetensors SIZE 6720992)
# --format from --out's extension when not given (.safetensors or .rlsw, any case; rlsw for any
# other name); a --format the extension contradicts is refused, exit 2, and nothing is written.
rls_export_cli_test(format_from_safetensors_extension PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net p --out ${EXPORT_OUT}/p-ext.safetensors"
  STDOUT "safetensors f32, 6,720,992 B" FILE ${EXPORT_OUT}/p-ext.safetensors SIZE 6720992)
rls_export_cli_test(format_from_extension_any_case PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net p --out ${EXPORT_OUT}/P-ext.SafeTensors"
  STDOUT "safetensors f32" FILE ${EXPORT_OUT}/P-ext.SafeTensors SIZE 6720992)
rls_export_cli_test(format_from_rlsw_extension PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net p --out ${EXPORT_OUT}/p-ext.rlsw"
  STDOUT "rlsw f32, 6,720,848 B" FILE ${EXPORT_OUT}/p-ext.rlsw SIZE 6720848)
rls_export_cli_test(format_other_extension_rlsw PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net p --out ${EXPORT_OUT}/p-ext.bin"
  STDOUT "rlsw f32, 6,720,848 B" FILE ${EXPORT_OUT}/p-ext.bin SIZE 6720848)
rls_export_cli_test(format_given_other_extension PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net p --format safetensors --out ${EXPORT_OUT}/p-ext.st"
  STDOUT "safetensors f32" FILE ${EXPORT_OUT}/p-ext.st SIZE 6720992)
rls_export_cli_test(format_extension_int8 PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --out ${EXPORT_OUT}/q8.safetensors"
  STDERR "--dtype int8 needs --format rlsw .*extension of --out .*q8\\.safetensors names safetensors")
set(format_mismatch_files ${EXPORT_OUT}/mismatch.safetensors ${EXPORT_OUT}/mismatch.rlsw
                          ${EXPORT_OUT}/mismatch.safetensors.tmp ${EXPORT_OUT}/mismatch.rlsw.tmp)
add_test(NAME cli.export.format_mismatch_clean
         COMMAND ${CMAKE_COMMAND} -E rm -f ${format_mismatch_files})
set_tests_properties(cli.export.format_mismatch_clean PROPERTIES LABELS tools
                     FIXTURES_SETUP export_mismatch_clean)
rls_export_cli_test(format_mismatch_rlsw PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  FIXTURES export_run export_mismatch_clean SETUP export_mismatch
  ARGS "--from ${EXPORT_RUN} --net p --format rlsw --out ${EXPORT_OUT}/mismatch.safetensors"
  STDERR "^rlshape-export: --format rlsw does not match --out .*/mismatch\\.safetensors: its extension names safetensors\n$")
rls_export_cli_test(format_mismatch_safetensors PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  FIXTURES export_run export_mismatch_clean SETUP export_mismatch
  ARGS "--from ${EXPORT_RUN} --net p --format safetensors --out ${EXPORT_OUT}/mismatch.rlsw"
  STDERR "--format safetensors does not match --out .*/mismatch\\.rlsw: its extension names rlsw")
add_test(NAME cli.export.format_mismatch_wrote_nothing
         COMMAND sh -c "for f; do if [ -e \"$f\" ]; then echo \"refused export wrote $f\"; exit 1; fi; done"
                 wrote_nothing ${format_mismatch_files})
set_tests_properties(cli.export.format_mismatch_wrote_nothing PROPERTIES LABELS tools
                     FIXTURES_REQUIRED export_mismatch)
rls_export_cli_test(q_int8_emit_c PROGRAM rlshape-export EXIT 0 FIXTURES export_run
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --rounding nearest --out ${EXPORT_OUT}/q8b.rlsw --emit-c ${EXPORT_OUT}/q8b.S --symbol rls_q"
  FILE ${EXPORT_OUT}/q8b.S)

# inspect and verify.
rls_export_cli_test(inspect PROGRAM rlshape-export EXIT 0 FIXTURES export_q8
  ARGS "inspect ${EXPORT_OUT}/q8.rlsw"
  STDOUT "dtype +int8.*6 +fc1.weight +int8 +512x3136 +73664 +1605632 +1679296 +512 scales")
rls_export_cli_test(verify_f32 PROGRAM rlshape-export EXIT 0 FIXTURES export_q32
  ARGS "verify ${EXPORT_OUT}/q.rlsw" STDOUT "ok \\(rlsw v1, f32, 4 actions, 10 tensors, 6720848 B")
rls_export_cli_test(verify_int8 PROGRAM rlshape-export EXIT 0 FIXTURES export_q8
  ARGS "verify ${EXPORT_OUT}/q8.rlsw" STDOUT "ok \\(rlsw v1, int8")
rls_export_cli_test(verify_bad_crc PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "verify ${CORPUS}/one_tensor_bad_crc.rlsw" STDERR "payload CRC .* expected [0-9a-f]+, found")
rls_export_cli_test(verify_truncated PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "verify ${CORPUS}/small_int8_truncated.rlsw" STDERR "total size expected 532 B")
rls_export_cli_test(verify_header_only PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "verify ${CORPUS}/header_only.rlsw" STDERR "expected")
rls_export_cli_test(verify_empty PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "verify ${CORPUS}/empty" STDERR "at least the 64 B header")
rls_export_cli_test(verify_not_the_network PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "verify ${CORPUS}/small_int8.rlsw" STDERR "expected 10 tensors, found 3")
rls_export_cli_test(verify_missing PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "verify ${EXPORT_OUT}/none.rlsw" STDERR "cannot open")
rls_export_cli_test(verify_no_file PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR ARGS "verify"
  STDERR "one FILE")

# emit-c: the .S assembles (it .incbins the file), the C source compiles.
rls_export_cli_test(emit_c PROGRAM rlshape-export EXIT 0 FIXTURES export_q8 SETUP export_c
  ARGS "emit-c ${EXPORT_OUT}/q8.rlsw --out ${EXPORT_OUT}/q8.c --symbol rls_q_weights"
  FILE ${EXPORT_OUT}/q8.c)
add_test(NAME cli.export.emit_c_compiles
         COMMAND ${CMAKE_C_COMPILER} -c ${EXPORT_OUT}/q8.c -o ${EXPORT_OUT}/q8.o)
set_tests_properties(cli.export.emit_c_compiles PROPERTIES LABELS tools TIMEOUT 300
                     FIXTURES_REQUIRED export_c)
rls_export_cli_test(emit_asm PROGRAM rlshape-export EXIT 0 FIXTURES export_q8 SETUP export_asm
  ARGS "emit-c ${EXPORT_OUT}/q8.rlsw --out ${EXPORT_OUT}/q8.S" FILE ${EXPORT_OUT}/q8.S)
add_test(NAME cli.export.emit_asm_assembles
         COMMAND ${CMAKE_C_COMPILER} -c ${EXPORT_OUT}/q8.S -o ${EXPORT_OUT}/q8s.o)
set_tests_properties(cli.export.emit_asm_assembles PROPERTIES LABELS tools TIMEOUT 120
                     FIXTURES_REQUIRED export_asm)
rls_export_cli_test(emit_bad_symbol PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "emit-c ${CORPUS}/small_f32.rlsw --out ${EXPORT_OUT}/x.c --symbol 9lives"
  STDERR "not a C identifier")
rls_export_cli_test(emit_refuses_bad_file PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "emit-c ${CORPUS}/one_tensor_bad_crc.rlsw --out ${EXPORT_OUT}/x.c" STDERR "CRC")

# Usage errors: exit 2, one line naming the flag.
rls_export_cli_test(no_out PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q" STDERR "--out FILE is required")
rls_export_cli_test(bad_dtype PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --dtype int4 --out ${EXPORT_OUT}/x" STDERR "--dtype")
rls_export_cli_test(bad_net PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net v --out ${EXPORT_OUT}/x" STDERR "--net")
rls_export_cli_test(int8_safetensors PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --dtype int8 --format safetensors --out ${EXPORT_OUT}/x"
  STDERR "needs --format rlsw")
rls_export_cli_test(unknown_flag PROGRAM rlshape-export EXIT 2 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_RUN} --net q --bits 4 --out ${EXPORT_OUT}/x" STDERR "--bits")
rls_export_cli_test(no_run PROGRAM rlshape-export EXIT 1 ONE_LINE_ERROR
  ARGS "--from ${EXPORT_OUT}/no-such-run --net q --out ${EXPORT_OUT}/x" STDERR "no-such-run/args")

# rlshape-sim eval runs both files.
rls_export_cli_test(eval_int8_vs_f32 PROGRAM rlshape-sim EXIT 0 FIXTURES "export_q8;export_q32"
  ARGS "eval --weights ${EXPORT_OUT}/q8.rlsw --grid 2 --reference ${EXPORT_OUT}/q.rlsw"
  STDOUT "int8, 4 actions\\) on 2x2: test session .*arena 83,072 B.*greedy action agrees on [0-9]+ of 4 states")
rls_export_cli_test(eval_dump_q PROGRAM rlshape-sim EXIT 0 FIXTURES export_q32
  ARGS "eval --weights ${EXPORT_OUT}/q.rlsw --grid 2 --dump-q"
  STDOUT "^cell,q0,q1,q2,q3\n1,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+\n2,.*\n4,[^\n]*\n$")
rls_export_cli_test(eval_bad_file PROGRAM rlshape-sim EXIT 1 ONE_LINE_ERROR
  ARGS "eval --weights ${CORPUS}/one_tensor_bad_crc.rlsw" STDERR "CRC")
rls_export_cli_test(eval_no_weights PROGRAM rlshape-sim EXIT 2 ONE_LINE_ERROR ARGS "eval --grid 5"
  STDERR "--weights FILE is required")
# eval --from a DQN run: its Q on the 2x2 grid the run trained on, every state (no task flag).
rls_export_cli_test(eval_from_dqn_run PROGRAM rlshape-sim EXIT 0 FIXTURES export_run
  ARGS "eval --from ${EXPORT_RUN} --dump-q"
  STDOUT "^cell,q0,q1,q2,q3\n1,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+\n2,.*\n4,[^\n]*\n$")
# eval --from reads the run's task and network: task flags and a file beside it are usage errors.
rls_export_cli_test(eval_from_with_task_flag PROGRAM rlshape-sim EXIT 2 ONE_LINE_ERROR
  ARGS "eval --from ${EXPORT_OUT}/never --grid 5" STDERR "--grid: --from reads the task from the run")
rls_export_cli_test(eval_from_and_weights PROGRAM rlshape-sim EXIT 2 ONE_LINE_ERROR
  ARGS "eval --from ${EXPORT_OUT}/never --weights ${EXPORT_OUT}/q.rlsw"
  STDERR "--weights FILE and --from RUN_DIR exclude each other")
rls_export_cli_test(eval_from_not_a_run PROGRAM rlshape-sim EXIT 1 ONE_LINE_ERROR
  ARGS "eval --from ${EXPORT_OUT}/never" STDERR "cannot read the run's flags")

# A run of --history 2 (conv1 sees the last two frames): its files say so in the header, conv1's
# weights hold two channels (f32 704 + 1,682,084 floats; int8 2,048 B more than one frame's), the
# int8 calibration runs on the stacks of walks, and eval feeds the files one frame a step.
set(EXPORT_RUN_H2 ${EXPORT_OUT}/run-h2)
add_test(NAME cli.export.clean_h2 COMMAND ${CMAKE_COMMAND} -E rm -rf ${EXPORT_RUN_H2})
set_tests_properties(cli.export.clean_h2 PROPERTIES LABELS tools FIXTURES_SETUP export_clean_h2)
rls_export_cli_test(train_h2 PROGRAM rlshape-sim EXIT 0 SETUP export_run_h2 FIXTURES export_clean_h2
  ARGS "train --grid 2 --history 2 --epochs 1 --steps-per-epoch 60 --replay-start 10 --replay-capacity 500 --p-epochs 3 --quiet --out ${EXPORT_RUN_H2}"
  FILE ${EXPORT_RUN_H2}/checkpoint)
rls_export_cli_test(h2_f32 PROGRAM rlshape-export EXIT 0 FIXTURES export_run_h2 SETUP export_h2_32
  ARGS "--from ${EXPORT_RUN_H2} --net q --out ${EXPORT_OUT}/h2.rlsw" STDOUT "rlsw f32, 6,729,040 B"
  FILE ${EXPORT_OUT}/h2.rlsw SIZE 6729040)
rls_export_cli_test(h2_int8 PROGRAM rlshape-export EXIT 0 FIXTURES export_run_h2 SETUP export_h2_8
  ARGS "--from ${EXPORT_RUN_H2} --net q --dtype int8 --out ${EXPORT_OUT}/h2-8.rlsw"
  STDOUT "rlsw int8, 1,687,568 B; calibrated on 5 stacks of 2 frames: the teacher's route \\(1\\) and a random walk \\(4\\), max \\|Q_int8 - Q_f32\\|"
  FILE ${EXPORT_OUT}/h2-8.rlsw SIZE 1687568)
rls_export_cli_test(h2_safetensors PROGRAM rlshape-export EXIT 0 FIXTURES export_run_h2
  ARGS "--from ${EXPORT_RUN_H2} --net p --out ${EXPORT_OUT}/h2p.safetensors"
  STDOUT "safetensors f32, 6,729,208 B" FILE ${EXPORT_OUT}/h2p.safetensors SIZE 6729208)
rls_export_cli_test(h2_inspect PROGRAM rlshape-export EXIT 0 FIXTURES export_h2_32
  ARGS "inspect ${EXPORT_OUT}/h2.rlsw"
  STDOUT "nature-dqn-84x84x2\\)\nhistory +2 frames .*0 +conv1.weight +f32 +32x8x8x2 +704 +16384")
rls_export_cli_test(h2_verify PROGRAM rlshape-export EXIT 0 FIXTURES export_h2_8
  ARGS "verify ${EXPORT_OUT}/h2-8.rlsw" STDOUT "ok \\(rlsw v1, int8, 4 actions, 2 frames of history, 10 tensors")
rls_export_cli_test(eval_h2_int8_vs_f32 PROGRAM rlshape-sim EXIT 0 FIXTURES "export_h2_8;export_h2_32"
  ARGS "eval --weights ${EXPORT_OUT}/h2-8.rlsw --grid 2 --reference ${EXPORT_OUT}/h2.rlsw"
  STDOUT "int8, 4 actions, 2 frames of history\\) on 2x2: test session .*arena 97,216 B.*greedy action agrees on [0-9]+ of 5 stacks of 2 frames \\([0-9.]+%: the teacher's route [01] of 1, a random walk [0-4] of 4\\)")
rls_export_cli_test(eval_h2_dump_q PROGRAM rlshape-sim EXIT 0 FIXTURES export_h2_32
  ARGS "eval --weights ${EXPORT_OUT}/h2.rlsw --grid 2 --dump-q --walk-steps 2"
  STDOUT "^walk,step,state,start,q0,q1,q2,q3\nroute,0,1,1,[^\n]*\nrandom,0,1,1,[^\n]*\nrandom,1,[0-9]+,[01],[^\n]*\n$")
rls_export_cli_test(eval_h2_reference_history PROGRAM rlshape-sim EXIT 1 ONE_LINE_ERROR
  FIXTURES "export_h2_32;export_q32"
  ARGS "eval --weights ${EXPORT_OUT}/h2.rlsw --grid 2 --reference ${EXPORT_OUT}/q.rlsw"
  STDERR "--reference has history 1, --weights history 2 \\(frames per input\\)")
