# The external task (--task external, docs/PROTOCOL.md): against `rlshape-sim serve` bit for bit,
# a SIGINT resume through the pipe, and every fault with its message, exit code and checkpoint.
# Included by tests/tools/CMakeLists.txt once rlshape-sim exists.

# A simulator of its own that misbehaves on request (tests/tools/fake_env.cc).
add_executable(rls_fake_env fake_env.cc)
target_link_libraries(rls_fake_env PRIVATE rls_env rls_runtime)
target_include_directories(rls_fake_env PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(rls_fake_env)

set(rls_serve_grid "$<TARGET_FILE:rlshape-sim> serve --task grid --grid 5")
add_test(NAME cli.external.serve_equivalence
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/external_serve_test.sh $<TARGET_FILE:rlshape-sim>
                 $<TARGET_FILE:rlshape-export> ${RLS_CLI_OUT}/external-serve)
# Stopped mid-epoch by SIGINT: the program's state is saved into the checkpoint and restored.
add_test(NAME cli.external.sigint_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_resume_test.sh $<TARGET_FILE:rlshape-sim>
                 ${RLS_CLI_OUT}/external-resume --task external --env-cmd ${rls_serve_grid})
add_test(NAME cli.external.faults
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/external_faults_test.sh $<TARGET_FILE:rlshape-sim>
                 $<TARGET_FILE:rls_fake_env> ${RLS_CLI_OUT}/external-faults)
# Export of an external run: int8 calibrated through the program, safetensors metadata naming it
# by its hello, eval --from through the program, render --task external refused.
add_test(NAME cli.external.export
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/external_export_test.sh $<TARGET_FILE:rlshape-sim>
                 $<TARGET_FILE:rlshape-export> ${RLS_CLI_OUT}/external-export)
set_tests_properties(cli.external.serve_equivalence cli.external.sigint_resume
                     cli.external.faults cli.external.export PROPERTIES LABELS tools TIMEOUT 600)

rls_cli_test(serve.help EXIT 0 ARGS "serve --help" STDOUT "usage: rlshape-sim serve")
# The task lists of --help are the registry's.
rls_cli_test(eval.help_lists_tasks EXIT 0 ARGS "eval --help"
             STDOUT "--task grid\\|maze\\|first-person\\|external\\]")
rls_cli_test(render.external_refused EXIT 2 ONE_LINE_ERROR
             STDERR "--task external: its states cannot be chosen, so render has none to draw"
             ARGS "render --task external --env-cmd true --cell 1 --out ${RLS_CLI_OUT}/never.pgm")
rls_cli_test(serve.external_refused EXIT 2 ONE_LINE_ERROR STDERR "serve serves grid, maze or"
             ARGS "serve --task external --env-cmd true")
rls_cli_test(train.env_cmd_without_external EXIT 2 ONE_LINE_ERROR
             STDERR "--env-cmd is for --task external, not grid"
             ARGS "train --grid 5 --env-cmd true --out ${RLS_CLI_OUT}/x-env")
rls_cli_test(train.external_without_env_cmd EXIT 2 ONE_LINE_ERROR
             STDERR "--task external needs --env-cmd"
             ARGS "train --task external --out ${RLS_CLI_OUT}/x-env")

# The Python example of the README (standard library only): recorded and learnt.
find_program(RLS_PYTHON3 python3)
if(RLS_PYTHON3)
  add_test(NAME cli.external.corridor_example
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/external_corridor_test.sh $<TARGET_FILE:rlshape-sim>
                   ${RLS_PYTHON3} ${PROJECT_SOURCE_DIR}/examples/corridor_env.py
                   ${RLS_CLI_OUT}/external-corridor)
  set_tests_properties(cli.external.corridor_example PROPERTIES LABELS tools TIMEOUT 600)
endif()
