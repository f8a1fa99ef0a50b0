# An application outside rlshape's build, as a user would write it: it finds the installed
# package and links it. Not part of the main build: the test package.consumer (tests/
# CMakeLists.txt, run_consumer.cmake) installs the build into a scratch prefix, configures this
# project with -DCMAKE_PREFIX_PATH=<prefix>, builds it and runs it.
cmake_minimum_required(VERSION 3.20)
project(rlshape_consumer LANGUAGES CXX)

find_package(rlshape 0.1 CONFIG REQUIRED)

# What the package hands its users: the include directory, C++17 and (sanitizer builds) a link
# option; never the libraries' own flags (no exceptions or RTTI, no FP contraction, the SIMD
# flags of the kernel files) nor their definitions.
foreach(target rlshape::runtime rlshape::kernels rlshape::models rlshape::env)
  foreach(property INTERFACE_COMPILE_OPTIONS INTERFACE_COMPILE_DEFINITIONS)
    get_target_property(value ${target} ${property})
    if(value)
      message(FATAL_ERROR "${target} exports ${property} ${value}: the libraries' own flags "
                          "must stay PRIVATE")
    endif()
  endforeach()
endforeach()

# No CMAKE_CXX_STANDARD here on purpose: C++17 must come from rlshape::runtime.
add_executable(rlshape-consumer main.cc)
target_link_libraries(rlshape-consumer PRIVATE rlshape::models rlshape::env rlshape::host
                      rlshape::heap_guard)
target_compile_options(rlshape-consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)

# Every installed header compiles on its own: it includes what it uses and needs no flag of the
# libraries'. One translation unit per header, found in the package's include directory.
get_target_property(include_dir rlshape::runtime INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB_RECURSE headers RELATIVE ${include_dir} ${include_dir}/*.h)
set(header_sources "")
foreach(header IN LISTS headers)
  string(MAKE_C_IDENTIFIER ${header} name)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/headers/${name}.cc)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n")
  list(APPEND header_sources ${source})
endforeach()
list(LENGTH headers header_count)
message(STATUS "rlshape: ${header_count} installed headers, each compiled alone")
add_library(rlshape_headers OBJECT ${header_sources})
target_link_libraries(rlshape_headers PRIVATE rlshape::models rlshape::env rlshape::host)
