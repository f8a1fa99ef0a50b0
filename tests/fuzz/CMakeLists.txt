# The fuzz targets of every parser that takes untrusted bytes, one <name>_fuzz.cc each. With the
# normal compiler: a ctest per target (label fuzz, fuzz.<name>_corpus) that replays its committed
# corpus, corpus/<name>, through it (under ASan in the asan preset). With -DRLS_FUZZ=ON (clang,
# the fuzz preset): also the libFuzzer binaries <name>_fuzzer, built together by the target
# rls_fuzzers and run by scripts/fuzz.sh.
if(NOT TARGET rls_models)
  return()
endif()

if(RLS_FUZZ)
  add_custom_target(rls_fuzzers)
endif()

# rls_fuzz_target(<name> LIBS <targets...>)
function(rls_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name}_fuzz_replay ${name}_fuzz.cc replay_main.cc)
  target_link_libraries(${name}_fuzz_replay PRIVATE ${ARG_LIBS})
  target_include_directories(${name}_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
  rls_target_defaults(${name}_fuzz_replay)
  add_test(NAME fuzz.${name}_corpus
           COMMAND ${name}_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 300)
  if(RLS_FUZZ)
    add_executable(${name}_fuzzer ${name}_fuzz.cc)
    target_link_libraries(${name}_fuzzer PRIVATE ${ARG_LIBS})
    target_include_directories(${name}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
    rls_target_defaults(${name}_fuzzer)
    rls_fuzzer_options(${name}_fuzzer)
    add_dependencies(rls_fuzzers ${name}_fuzzer)
  endif()
endfunction()

rls_fuzz_target(weight_file LIBS rls_models rls_runtime)
rls_fuzz_target(npy_file LIBS rls_runtime)
rls_fuzz_target(demo_folder LIBS rls_host rls_runtime)
rls_fuzz_target(checkpoint LIBS rls_models rls_runtime)
rls_fuzz_target(nav_map LIBS rls_env rls_runtime)
rls_fuzz_target(external_protocol LIBS rls_env rls_runtime)
if(TARGET rls_tools_common)
  rls_fuzz_target(run_flags LIBS rls_tools_common)

  # The seed corpora's generator (not built by default): after a format change,
  #   cmake --build build/release --target fuzz_make_seeds
  #   build/release/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
  # rewrites the generated seeds (make_seed-* files; found inputs kept beside them stay).
  add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cc)
  target_link_libraries(fuzz_make_seeds PRIVATE rls_tools_common)
  target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
  rls_target_defaults(fuzz_make_seeds)
endif()
