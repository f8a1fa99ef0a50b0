# What every bare-metal Cortex-M build shares, with Debian's gcc-arm-none-eabi and newlib-nano:
# the tools, sections per function, the C++ flags firmware needs and the link. The per-core files
# (arm-none-eabi-cortex-m7.cmake, arm-none-eabi-cortex-m55.cmake) set CMAKE_SYSTEM_PROCESSOR and
# RLS_CPU_FLAGS, then include this one.
set(CMAKE_SYSTEM_NAME Generic)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")

# Nothing can run or link a test program for a board without a linker script: try_compile builds
# static libraries instead of executables.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Sections per function/object so --gc-sections drops the training half of models/ and whatever
# else main never reaches.
set(RLS_SECTION_FLAGS "-ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${RLS_CPU_FLAGS} ${RLS_SECTION_FLAGS}")
# No exceptions, no RTTI; no thread-safe statics, because the guard functions in libsupc++ are
# built with exceptions and drag in the unwinder (and its malloc); firmware has one thread.
set(CMAKE_CXX_FLAGS_INIT
    "${RLS_CPU_FLAGS} ${RLS_SECTION_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${RLS_CPU_FLAGS}")
# newlib-nano (small printf, no locale tables); the startup file is ours, so no crt0.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${RLS_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
