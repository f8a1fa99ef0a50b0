if(CMAKE_CROSSCOMPILING)
  include(${PROJECT_SOURCE_DIR}/cmake/RlsCrossGTest.cmake)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# The main every test binary runs (RLS_KERNELS chooses the kernel path, as for the programs).
add_library(rls_test_main STATIC test_main.cc)
target_link_libraries(rls_test_main PUBLIC GTest::gtest rls_kernels)
target_include_directories(rls_test_main PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(rls_test_main)

# rls_add_test(<name> LABEL <labels...> SOURCES <files...> LIBS <targets...> [TIMEOUT s] [WHOLE])
# One GoogleTest executable, its tests registered with ctest under the given label. Every test
# binary links the heap guard so that any test can assert on allocations.
function(rls_add_test name)
  cmake_parse_arguments(ARG "WHOLE" "TIMEOUT" "LABEL;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:rls_heap_guard>)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} rls_runtime GTest::gtest rls_test_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  rls_target_defaults(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  if(ARG_WHOLE)
    # One ctest entry for the whole binary: needed for several labels, which
    # gtest_discover_tests flattens.
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABEL}" TIMEOUT ${ARG_TIMEOUT})
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
                         DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(runtime)
add_subdirectory(kernels)
add_subdirectory(env)
add_subdirectory(models)
add_subdirectory(tools)
add_subdirectory(firmware)
add_subdirectory(fuzz)

# rlshape as a package: install this build into a scratch prefix, then configure, build and run
# tests/consumer (an application that is not part of this build) against it with the same
# generator and compiler. Host builds only: a cross build's consumer could not run here.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME package.consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                   "-DGENERATOR=${CMAKE_GENERATOR}" -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                   -DBUILD_TYPE=$<CONFIG>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 600)
endif()
