# Host tests of the firmware's own pieces (label firmware, beside the firmware's expected-table
# check in tools/firmware). The firmware's vsnprintf (tools/firmware/tiny_printf.c), built on the
# host under other names and compared with libc's.
add_executable(tiny_printf_test tiny_printf_test.cc
               ${PROJECT_SOURCE_DIR}/tools/firmware/tiny_printf.c)
target_compile_definitions(tiny_printf_test PRIVATE RLS_TINY_PRINTF_HOST_TEST=1)
target_include_directories(tiny_printf_test PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(tiny_printf_test)
# It truncates on purpose, to compare the return value and the cut-off text with libc's.
target_compile_options(tiny_printf_test PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-format-truncation>)
add_test(NAME firmware.tiny_printf_matches_libc COMMAND tiny_printf_test)
set_tests_properties(firmware.tiny_printf_matches_libc PROPERTIES LABELS firmware TIMEOUT 60)
# rlshape-firmware-table's refusals (tasks the firmware cannot draw, a file of the wrong action
# count) and what --net pi adds, on the committed weights; host builds with the tools only.
if(TARGET rlshape-firmware-table AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME firmware.table_refusals
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/table_refusals_test.sh
                   $<TARGET_FILE:rlshape-firmware-table>
                   ${PROJECT_SOURCE_DIR}/tools/firmware/weights
                   ${CMAKE_CURRENT_BINARY_DIR}/table_refusals)
  set_tests_properties(firmware.table_refusals PROPERTIES LABELS firmware TIMEOUT 120)
endif()
