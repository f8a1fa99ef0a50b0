cmake_minimum_required(VERSION 3.20)
project(rlshape VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RLS_WERROR "Treat warnings as errors" OFF)
option(RLS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RLS_BUILD_TOOLS "Build the host tools (sim, export, bench)" ON)
option(RLS_FIRMWARE "Bare-metal build: libraries and firmware only" OFF)
option(RLS_SANITIZE "Build with ASan + UBSan" OFF)
option(RLS_TSAN "Build with ThreadSanitizer" OFF)
option(RLS_FUZZ "Build the libFuzzer targets (clang only)" OFF)

include(GNUInstallDirs)
include(cmake/RlsWarnings.cmake)
include(cmake/RlsFuzz.cmake)

# Libraries that go into firmware: no exceptions, no RTTI.
set(RLS_EMBEDDED_FLAGS -fno-exceptions -fno-rtti)

add_subdirectory(runtime)
add_subdirectory(kernels)
add_subdirectory(env)
add_subdirectory(models)
# Installing the libraries as a CMake package (cmake --install).
include(cmake/RlsInstall.cmake)

if(NOT RLS_FIRMWARE AND RLS_BUILD_TESTS)
  enable_testing()
endif()

if(RLS_FIRMWARE)
  # The Cortex-M image: libraries above plus tools/firmware (tools/CMakeLists.txt adds only that
  # in a firmware build); its tests run it under QEMU.
  enable_testing()
  add_subdirectory(tools)
elseif(RLS_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(NOT RLS_FIRMWARE AND RLS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
