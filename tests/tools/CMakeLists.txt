# Tests of the tool programs (tools label): their library pieces as GoogleTest, and the command
# lines themselves through run_cli.cmake.

if(NOT TARGET rlshape-sim)
  return()
endif()

# The image writer and sheet are compiled straight from tools/sim; the program has no library.
# One ctest entry for the whole binary so it can carry both labels: the issue that asked for the
# PNG check counts it with the env tests.
add_executable(sim_image_tests
  image_io_test.cc
  grid_sheet_test.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/image_io.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/grid_sheet.cc
  $<TARGET_OBJECTS:rls_heap_guard>)
target_link_libraries(sim_image_tests PRIVATE rls_env rls_host rls_runtime GTest::gtest
                      GTest::gtest_main)
target_include_directories(sim_image_tests PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(sim_image_tests)
add_test(NAME sim_image_tests COMMAND sim_image_tests)
set_tests_properties(sim_image_tests PROPERTIES LABELS "tools;env" TIMEOUT 120)

set(RLS_CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
file(MAKE_DIRECTORY ${RLS_CLI_OUT})

# rls_cli_test(<name> EXIT <code> ARGS <"argument string"> [STDOUT <regex>] [STDERR <regex>]
#              [ONE_LINE_ERROR] [FILE <path> [SIZE <bytes>]])
function(rls_cli_test name)
  cmake_parse_arguments(ARG "ONE_LINE_ERROR" "EXIT;ARGS;STDOUT;STDERR;FILE;SIZE" "" ${ARGN})
  set(defines -DPROGRAM=$<TARGET_FILE:rlshape-sim> "-DARGS=${ARG_ARGS}" -DEXPECT_EXIT=${ARG_EXIT})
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
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} ${defines} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS tools TIMEOUT 120)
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
