# Bare-metal Cortex-M55 (ARMv8.1-M Mainline with Helium, MVE). Used by the cortex-m55 preset for
# tools/firmware on the MPS3 AN547 image; another M55 part keeps this file and changes only the
# linker script (tools/firmware/).
set(CMAKE_SYSTEM_PROCESSOR cortex-m55)
# -mcpu=cortex-m55 alone means armv8.1-m.main+fp.dp+mve.fp (GCC 12's -mfpu=auto): the
# double-precision FPU plus integer and float MVE, so arm_mve.h is usable everywhere and
# __ARM_FEATURE_MVE is 3. Hard float: floats in s-registers; GCC links newlib's
# thumb/v8-m.main+dp/hard multilib for it, which never touches the vector registers, so it is
# ABI-compatible with the MVE code.
set(RLS_CPU_FLAGS "-mcpu=cortex-m55 -mthumb -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
