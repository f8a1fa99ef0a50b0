find_package(GTest REQUIRED)
include(GoogleTest)

# rls_add_test(<name> LABEL <label> SOURCES <files...> LIBS <targets...>)
# One GoogleTest executable, its tests registered with ctest under the given label. Every test
# binary links the heap guard so that any test can assert on allocations.
function(rls_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:rls_heap_guard>)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} rls_runtime GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  rls_target_defaults(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(runtime)
add_subdirectory(kernels)
add_subdirectory(env)
add_subdirectory(models)
add_subdirectory(tools)
