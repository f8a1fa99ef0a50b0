# Bare-metal Cortex-M7 (ARMv7E-M, double-precision FPv5 FPU). Used by the cortex-m7 preset for
# tools/firmware; a port to another Cortex-M7 board keeps this file and changes only the linker
# script and startup (tools/firmware/).
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
# fpv5-d16 + hard float: the M7's FPU does single and double in hardware and floats are passed in
# s-registers. Every object of the image (and newlib's multilib) must agree on this ABI.
set(RLS_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
