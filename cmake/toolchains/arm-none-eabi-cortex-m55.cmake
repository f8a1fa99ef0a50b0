# Bare-metal Cortex-M55 (ARMv8.1-M Mainline with Helium, MVE) with Debian's gcc-arm-none-eabi and
# newlib-nano. Used by the cortex-m55 preset for tools/firmware on the MPS3 AN547 image; another
# M55 part keeps this file and changes only the linker script (tools/firmware/).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m55)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")

set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# -mcpu=cortex-m55 alone means armv8.1-m.main+fp.dp+mve.fp (GCC 12's -mfpu=auto): the
# double-precision FPU plus integer and float MVE, so arm_mve.h is usable everywhere and
# __ARM_FEATURE_MVE is 3. Hard float: floats in s-registers; GCC links newlib's
# thumb/v8-m.main+dp/hard multilib for it, which never touches the vector registers, so it is
# ABI-compatible with the MVE code.
set(RLS_CPU_FLAGS "-mcpu=cortex-m55 -mthumb -mfloat-abi=hard")
set(RLS_SECTION_FLAGS "-ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${RLS_CPU_FLAGS} ${RLS_SECTION_FLAGS}")
# As for the M7: no exceptions, RTTI or thread-safe statics (their guards pull in the unwinder).
set(CMAKE_CXX_FLAGS_INIT
    "${RLS_CPU_FLAGS} ${RLS_SECTION_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${RLS_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${RLS_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
