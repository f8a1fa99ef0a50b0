# Cross build for aarch64 Linux controllers (Cortex-A53/A72/A76 class) with Debian's
# g++-aarch64-linux-gnu. Binaries are static so that qemu-aarch64-static runs them without an
# aarch64 sysroot on the host, and so that a board needs nothing but the binary copied over.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# NEON (Advanced SIMD) is baseline on ARMv8-A: no -mfpu flag needed; kernels/ selects gemm_neon.cc
# from CMAKE_SYSTEM_PROCESSOR.
# --allow-multiple-definition: runtime/host/heap_guard.cc replaces malloc/free and forwards to
# glibc's __libc_malloc/__libc_free; in static glibc those live in the same object (malloc.o) as
# malloc itself, so the linker sees two malloc definitions. The first one (the heap guard's, objects come
# before libc.a) wins, which is exactly what dynamic linking does. Real duplicate definitions in
# rlshape's own code are still caught by the host builds, which link dynamically.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static -Wl,--allow-multiple-definition")

# ctest (and gtest_discover_tests at build time) run every test binary through the emulator.
find_program(RLS_QEMU_AARCH64 qemu-aarch64-static)
if(RLS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${RLS_QEMU_AARCH64})
endif()

# Look for libraries and headers in the cross toolchain's tree only, programs on the host.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
