# Runs the firmware under QEMU's model of an MPS board (MACHINE: mps2-an500, the default, or
# mps3-an547) and passes only when QEMU exits 0 (the firmware's semihosting SYS_EXIT with
# ADP_Stopped_ApplicationExit) and the firmware printed its PASS line. Script mode:
#   cmake -DQEMU=... -DELF=... [-DMACHINE=...] [-DTIMEOUT=s] -P RlsRunFirmware.cmake
#   -semihosting-config target=native: semihosting I/O and exit go to QEMU's own stdout/exit code.
#   -monitor none -serial none: nothing else writes to stdout or waits on stdin.
#   -icount shift=0: the virtual clock advances 1 ns per guest instruction, so the firmware's
#   SysTick reads count instructions (tools/firmware/instruction_count.h).
if(NOT TIMEOUT)
  set(TIMEOUT 240)
endif()
if(NOT MACHINE)
  set(MACHINE mps2-an500)
endif()
execute_process(
  COMMAND ${QEMU} -M ${MACHINE} -nographic -monitor none -serial none -icount shift=0
          -semihosting-config enable=on,target=native -kernel ${ELF}
  RESULT_VARIABLE exit_code OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT ${TIMEOUT})
message("${out}${err}")
if(NOT "${exit_code}" STREQUAL "0")
  message(FATAL_ERROR "firmware: qemu-system-arm exited with '${exit_code}' (want 0)")
endif()
if(NOT "${out}${err}" MATCHES "rlshape-firmware: PASS")
  message(FATAL_ERROR "firmware: exit 0 but no PASS line")
endif()
