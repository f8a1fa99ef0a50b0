# tools/firmware: the Cortex-M7 and M55 example (firmware build, RLS_FIRMWARE=ON) and, in host
# builds, the program that makes the table of greedy actions the firmware is checked against.
set(RLS_FIRMWARE_WEIGHTS ${CMAKE_CURRENT_SOURCE_DIR}/weights/q5x5_int8.rlsw CACHE FILEPATH
    "rlsw file embedded in the firmware (weights/regenerate.sh makes it and its table)")
set(RLS_FIRMWARE_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/weights/q5x5_int8_expected.h)

if(NOT RLS_FIRMWARE)
  # Host: rlshape-firmware-table WEIGHTS --out HEADER. The test checks that the committed table is
  # what this build's inference makes of the committed weights, so the two cannot drift apart.
  add_executable(rlshape-firmware-table expected_table.cc)
  target_link_libraries(rlshape-firmware-table PRIVATE rls_models rls_env rls_runtime)
  rls_target_defaults(rlshape-firmware-table)
  if(RLS_BUILD_TESTS)
    add_test(NAME firmware.expected_table_is_current
             COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DPROGRAM=$<TARGET_FILE:rlshape-firmware-table>
                     -DWEIGHTS=${RLS_FIRMWARE_WEIGHTS} -DTABLE=${RLS_FIRMWARE_TABLE}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/expected_check.h
                     -P ${PROJECT_SOURCE_DIR}/cmake/RlsCompareTable.cmake)
    set_tests_properties(firmware.expected_table_is_current PROPERTIES LABELS firmware TIMEOUT 300)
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

add_executable(rlshape-firmware main.cc startup_cm7.c semihosting.c tiny_printf.c
               instruction_count.c kernel_check.cc weights.S)
set_target_properties(rlshape-firmware PROPERTIES SUFFIX .elf LINK_DEPENDS ${RLS_LINKER_SCRIPT})
target_link_libraries(rlshape-firmware PRIVATE rls_models rls_env rls_kernels rls_runtime)
target_include_directories(rlshape-firmware PRIVATE ${PROJECT_SOURCE_DIR})
rls_embedded_library(rlshape-firmware)
target_compile_definitions(rlshape-firmware PRIVATE "RLS_WEIGHTS_FILE=\"${RLS_FIRMWARE_WEIGHTS}\""
                           RLS_BOARD_${RLS_FIRMWARE_BOARD})
set_source_files_properties(weights.S PROPERTIES OBJECT_DEPENDS ${RLS_FIRMWARE_WEIGHTS})
set_source_files_properties(main.cc PROPERTIES OBJECT_DEPENDS ${RLS_FIRMWARE_TABLE})
target_link_options(rlshape-firmware PRIVATE -T${RLS_LINKER_SCRIPT}
                    -Wl,-Map=$<TARGET_FILE_DIR:rlshape-firmware>/rlshape-firmware.map
                    -Wl,--print-memory-usage)

# After every link: fail if the image references the heap, then print the footprint.
add_custom_command(TARGET rlshape-firmware POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:rlshape-firmware>
          -P ${PROJECT_SOURCE_DIR}/cmake/RlsNoHeapCheck.cmake
  COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DNM=${CMAKE_NM}
          -DELF=$<TARGET_FILE:rlshape-firmware>
          -DREPORT=$<TARGET_FILE_DIR:rlshape-firmware>/footprint.txt
          -P ${PROJECT_SOURCE_DIR}/cmake/RlsFootprint.cmake
  VERBATIM)

# The same check as a test, so `ctest --preset cortex-m7` says it too.
add_test(NAME firmware.no_heap_in_image
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:rlshape-firmware>
                 -P ${PROJECT_SOURCE_DIR}/cmake/RlsNoHeapCheck.cmake)
set_tests_properties(firmware.no_heap_in_image PROPERTIES LABELS firmware TIMEOUT 60)

find_program(RLS_QEMU_SYSTEM_ARM qemu-system-arm)
if(RLS_QEMU_SYSTEM_ARM)
  # Passes only if QEMU exits 0 (the firmware's semihosting exit) and the PASS line was printed.
  add_test(NAME firmware.qemu_${RLS_FIRMWARE_BOARD}
           COMMAND ${CMAKE_COMMAND} -DQEMU=${RLS_QEMU_SYSTEM_ARM} -DMACHINE=${RLS_QEMU_MACHINE}
                   -DELF=$<TARGET_FILE:rlshape-firmware> -DTIMEOUT=240
                   -P ${PROJECT_SOURCE_DIR}/cmake/RlsRunFirmware.cmake)
  set_tests_properties(firmware.qemu_${RLS_FIRMWARE_BOARD} PROPERTIES LABELS firmware TIMEOUT 300)
else()
  message(WARNING "qemu-system-arm not found: the firmware will build but not run under ctest")
endif()
