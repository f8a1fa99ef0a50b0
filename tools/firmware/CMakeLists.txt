# tools/firmware: the Cortex-M7 and M55 example (firmware build, RLS_FIRMWARE=ON) and, in host
# builds, the program that makes the table of greedy actions the firmware is checked against.
set(RLS_FIRMWARE_WEIGHTS ${CMAKE_CURRENT_SOURCE_DIR}/weights/q5x5_int8.rlsw CACHE FILEPATH
    "rlsw file embedded in the firmware (weights/regenerate.sh makes it and its table)")
set(RLS_FIRMWARE_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/weights/q5x5_int8_expected.h CACHE FILEPATH
    "its table (rlshape-firmware-table WEIGHTS [task flags] --out HEADER)")
# The same firmware for an agent of 4 frames of history (train --history 4): Q keeps the frames in
# its arena and the table is a walk (the teacher's route and a random walk) instead of every cell.
set(RLS_FIRMWARE_H4_WEIGHTS ${CMAKE_CURRENT_SOURCE_DIR}/weights/q5x5_h4_int8.rlsw CACHE FILEPATH
    "rlsw file of rlshape-firmware-h4")
set(RLS_FIRMWARE_H4_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/weights/q5x5_h4_int8_expected.h CACHE
    FILEPATH "its table")
# The first-person task (rlshape-firmware-fp-h4): an agent of 4 frames trained on rooms3 with plain
# walls; the map comes in the table, the firmware renders each step's view with env/'s raycaster.
# RLS_FIRMWARE_FP_TABLE_ARGS: the task flags the table was made with, for the host's check that
# the committed table is current.
set(RLS_FIRMWARE_FP_WEIGHTS ${CMAKE_CURRENT_SOURCE_DIR}/weights/fp_rooms3_plain_h4_int8.rlsw
    CACHE FILEPATH "rlsw file of rlshape-firmware-fp-h4")
set(RLS_FIRMWARE_FP_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/weights/fp_rooms3_plain_h4_int8_expected.h
    CACHE FILEPATH "its table")
set(RLS_FIRMWARE_FP_TABLE_ARGS "--task;first-person;--map;rooms3;--wall-tags;off;--walk-steps;40"
    CACHE STRING "the task flags the first-person table was made with (a ;-list)")
# An actor-critic's policy (rlshape-firmware-pi): the trunk and the logits of a shaped A2C run on
# the 5x5 grid (rlshape-export --net pi), greedy on the logits. The rlsw header does not say which
# network a file holds, so its table is made with --net pi (RLS_FIRMWARE_PI_TABLE_ARGS) and says so
# (kPolicy), and the firmware's lines say "policy".
set(RLS_FIRMWARE_PI_WEIGHTS ${CMAKE_CURRENT_SOURCE_DIR}/weights/pi5x5_int8.rlsw CACHE FILEPATH
    "rlsw file of rlshape-firmware-pi")
set(RLS_FIRMWARE_PI_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/weights/pi5x5_int8_expected.h CACHE
    FILEPATH "its table")
set(RLS_FIRMWARE_PI_TABLE_ARGS "--net;pi" CACHE STRING
    "the flags the policy's table was made with (a ;-list)")
# Each image takes any agent's file and the table rlshape-firmware-table makes of it with the
# agent's task flags (-DRLS_FIRMWARE_FP_WEIGHTS=my.rlsw -DRLS_FIRMWARE_FP_TABLE=my_expected.h):
# the task (a table with the map's text is first-person) and the frames of history (kHistory,
# 1 without it) are read from the table when configuring (docs/BOARDS.md).

if(NOT RLS_FIRMWARE)
  # Host: rlshape-firmware-table WEIGHTS --out HEADER. The test checks that the committed table is
  # what this build's inference makes of the committed weights, so the two cannot drift apart.
  # The walk of a K > 1 table comes from the exporter's code (tools/common/task_stacks.h).
  add_executable(rlshape-firmware-table expected_table.cc)
  target_link_libraries(rlshape-firmware-table PRIVATE rls_tools_common rls_models rls_env
                        rls_runtime)
  rls_target_defaults(rlshape-firmware-table)
  if(RLS_BUILD_TESTS)
    add_test(NAME firmware.expected_table_is_current
             COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DPROGRAM=$<TARGET_FILE:rlshape-firmware-table>
                     -DWEIGHTS=${RLS_FIRMWARE_WEIGHTS} -DTABLE=${RLS_FIRMWARE_TABLE}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/expected_check.h
                     -P ${PROJECT_SOURCE_DIR}/cmake/RlsCompareTable.cmake)
    set_tests_properties(firmware.expected_table_is_current PROPERTIES LABELS firmware TIMEOUT 300)
    add_test(NAME firmware.expected_table_h4_is_current
             COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DPROGRAM=$<TARGET_FILE:rlshape-firmware-table>
                     -DWEIGHTS=${RLS_FIRMWARE_H4_WEIGHTS} -DTABLE=${RLS_FIRMWARE_H4_TABLE}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/expected_h4_check.h
                     -P ${PROJECT_SOURCE_DIR}/cmake/RlsCompareTable.cmake)
    set_tests_properties(firmware.expected_table_h4_is_current PROPERTIES LABELS firmware
                         TIMEOUT 300)
    add_test(NAME firmware.expected_table_fp_h4_is_current
             COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DPROGRAM=$<TARGET_FILE:rlshape-firmware-table>
                     -DWEIGHTS=${RLS_FIRMWARE_FP_WEIGHTS} -DTABLE=${RLS_FIRMWARE_FP_TABLE}
                     "-DARGS=${RLS_FIRMWARE_FP_TABLE_ARGS}"
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/expected_fp_h4_check.h
                     -P ${PROJECT_SOURCE_DIR}/cmake/RlsCompareTable.cmake)
    set_tests_properties(firmware.expected_table_fp_h4_is_current PROPERTIES LABELS firmware
                         TIMEOUT 300)
    add_test(NAME firmware.expected_table_pi_is_current
             COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DPROGRAM=$<TARGET_FILE:rlshape-firmware-table>
                     -DWEIGHTS=${RLS_FIRMWARE_PI_WEIGHTS} -DTABLE=${RLS_FIRMWARE_PI_TABLE}
                     "-DARGS=${RLS_FIRMWARE_PI_TABLE_ARGS}"
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/expected_pi_check.h
                     -P ${PROJECT_SOURCE_DIR}/cmake/RlsCompareTable.cmake)
    set_tests_properties(firmware.expected_table_pi_is_current PROPERTIES LABELS firmware
                         TIMEOUT 300)
    # The firmware's formatter is checked against libc by tests/firmware.
  endif()
  return()
endif()

enable_language(ASM)
# The board follows the core: the M55 runs on QEMU's MPS3 AN547 (Corstone-300), anything else on
# the MPS2 AN500 (Cortex-M7). The code is the same; the memory map, the machine and SysTick's clock
# (instruction_count.h) differ.
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "cortex-m55")
  set(RLS_FIRMWARE_BOARD mps3_an547)
  set(RLS_QEMU_MACHINE mps3-an547)
else()
  set(RLS_FIRMWARE_BOARD mps2_an500)
  set(RLS_QEMU_MACHINE mps2-an500)
endif()
set(RLS_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/${RLS_FIRMWARE_BOARD}.ld)

find_program(RLS_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT RLS_QEMU_SYSTEM_ARM)
  message(WARNING "qemu-system-arm not found: the firmware will build but not run under ctest")
endif()

# rls_firmware(<target> <suffix> <weights.rlsw> <table.h>): one image of the firmware with its
# weights in flash and the table it checks itself against (a walk when the agent has K > 1 frames
# of history or the task is first-person); its footprint report, the no-heap check and the run
# under QEMU, each named with <suffix> ("" for the one-frame agent). The task and K come from the
# table: kMapText makes it first-person, kHistory gives K (1 without it); kPolicy says the file
# is an actor-critic's policy rather than Q.
function(rls_firmware target suffix weights table)
  if(NOT EXISTS ${table})
    message(FATAL_ERROR "${target}: no table ${table} (rlshape-firmware-table WEIGHTS [task flags] "
                        "--out HEADER makes it)")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${table})
  file(STRINGS ${table} history REGEX "^constexpr int kHistory = [0-9]+")
  # (file(STRINGS) escapes the line's ';', so the number is matched without it.)
  string(REGEX REPLACE "^constexpr int kHistory = ([0-9]+).*" "\\1" history "${history}")
  if(history STREQUAL "")
    set(history 1)
  endif()
  file(STRINGS ${table} map_text REGEX "^constexpr const char kMapText")
  if(map_text STREQUAL "")
    set(first_person 0)
  else()
    set(first_person 1)
  endif()
  file(STRINGS ${table} policy_line REGEX "^constexpr bool kPolicy = true")
  if(policy_line STREQUAL "")
    set(policy 0)
    set(net_text Q)
  else()
    set(policy 1)
    set(net_text policy)
  endif()
  set(task_text grid)
  if(first_person)
    set(task_text first-person)
  endif()
  message(STATUS
          "${target}: ${net_text}, ${task_text}, ${history} frame(s) of history, ${weights}")
  add_executable(${target} main.cc startup_cortexm.c semihosting.c tiny_printf.c
                 instruction_count.c kernel_check.cc weights.S)
  set_target_properties(${target} PROPERTIES SUFFIX .elf LINK_DEPENDS ${RLS_LINKER_SCRIPT})
  target_link_libraries(${target} PRIVATE rls_models rls_env rls_kernels rls_runtime)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  rls_embedded_library(${target})
  target_compile_definitions(${target} PRIVATE "RLS_WEIGHTS_FILE=\"${weights}\""
                             "RLS_FIRMWARE_TABLE_HEADER=\"${table}\""
                             RLS_FIRMWARE_HISTORY=${history}
                             RLS_FIRMWARE_FIRST_PERSON=${first_person}
                             RLS_FIRMWARE_POLICY=${policy}
                             RLS_BOARD_${RLS_FIRMWARE_BOARD})
  # Each target compiles these with its own definitions; the dependencies are per source, so
  # both files are listed for both images.
  set(all_weights ${RLS_FIRMWARE_WEIGHTS} ${RLS_FIRMWARE_H4_WEIGHTS} ${RLS_FIRMWARE_FP_WEIGHTS}
                  ${RLS_FIRMWARE_PI_WEIGHTS})
  set(all_tables ${RLS_FIRMWARE_TABLE} ${RLS_FIRMWARE_H4_TABLE} ${RLS_FIRMWARE_FP_TABLE}
                 ${RLS_FIRMWARE_PI_TABLE})
  set_source_files_properties(weights.S PROPERTIES OBJECT_DEPENDS "${all_weights}")
  set_source_files_properties(main.cc PROPERTIES OBJECT_DEPENDS "${all_tables}")
  target_link_options(${target} PRIVATE -T${RLS_LINKER_SCRIPT}
                      -Wl,-Map=$<TARGET_FILE_DIR:${target}>/${target}.map
                      -Wl,--print-memory-usage)

  # After every link: fail if the image references the heap, then print the footprint.
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:${target}>
            -P ${PROJECT_SOURCE_DIR}/cmake/RlsNoHeapCheck.cmake
    COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DNM=${CMAKE_NM}
            -DELF=$<TARGET_FILE:${target}>
            -DREPORT=$<TARGET_FILE_DIR:${target}>/footprint${suffix}.txt
            -P ${PROJECT_SOURCE_DIR}/cmake/RlsFootprint.cmake
    VERBATIM)

  # The same check as a test, so `ctest --preset cortex-m7` says it too.
  add_test(NAME firmware.no_heap_in_image${suffix}
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:${target}>
                   -P ${PROJECT_SOURCE_DIR}/cmake/RlsNoHeapCheck.cmake)
  set_tests_properties(firmware.no_heap_in_image${suffix} PROPERTIES LABELS firmware TIMEOUT 60)

  if(RLS_QEMU_SYSTEM_ARM)
    # Passes only if QEMU exits 0 (the firmware's semihosting exit) and the PASS line was printed.
    add_test(NAME firmware.qemu_${RLS_FIRMWARE_BOARD}${suffix}
             COMMAND ${CMAKE_COMMAND} -DQEMU=${RLS_QEMU_SYSTEM_ARM} -DMACHINE=${RLS_QEMU_MACHINE}
                     -DELF=$<TARGET_FILE:${target}> -DTIMEOUT=240
                     -P ${PROJECT_SOURCE_DIR}/cmake/RlsRunFirmware.cmake)
    set_tests_properties(firmware.qemu_${RLS_FIRMWARE_BOARD}${suffix} PROPERTIES LABELS firmware
                         TIMEOUT 300)
  endif()
endfunction()

rls_firmware(rlshape-firmware "" ${RLS_FIRMWARE_WEIGHTS} ${RLS_FIRMWARE_TABLE})
rls_firmware(rlshape-firmware-h4 _h4 ${RLS_FIRMWARE_H4_WEIGHTS} ${RLS_FIRMWARE_H4_TABLE})
rls_firmware(rlshape-firmware-fp-h4 _fp_h4 ${RLS_FIRMWARE_FP_WEIGHTS} ${RLS_FIRMWARE_FP_TABLE})
rls_firmware(rlshape-firmware-pi _pi ${RLS_FIRMWARE_PI_WEIGHTS} ${RLS_FIRMWARE_PI_TABLE})
