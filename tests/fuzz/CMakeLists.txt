# The weight file reader's fuzz target. With the normal compiler: a ctest (label fuzz) that
# replays the committed corpus through it (under ASan in the asan preset). With clang and
# -DRLS_FUZZ=ON: also the libFuzzer binary, e.g.
#   build/<dir>/tests/fuzz/weight_file_fuzzer -max_total_time=60 tests/fuzz/corpus
option(RLS_FUZZ "Build the libFuzzer targets (clang only)" OFF)

if(NOT TARGET rls_models)
  return()
endif()

add_executable(weight_file_fuzz_replay weight_file_fuzz.cc replay_main.cc)
target_link_libraries(weight_file_fuzz_replay PRIVATE rls_models rls_runtime)
target_include_directories(weight_file_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(weight_file_fuzz_replay)
add_test(NAME fuzz.weight_file_corpus
         COMMAND weight_file_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz.weight_file_corpus PROPERTIES LABELS fuzz TIMEOUT 120)

if(RLS_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(weight_file_fuzzer weight_file_fuzz.cc)
  target_link_libraries(weight_file_fuzzer PRIVATE rls_models rls_runtime)
  target_include_directories(weight_file_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(weight_file_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(weight_file_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
