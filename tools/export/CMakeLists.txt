# The writers are a library so the tests build files the same way the tool does.
add_library(rls_export STATIC rlsw_writer.cc int8_calibration.cc grid_calibration.cc)
target_link_libraries(rls_export PUBLIC rls_models rls_env rls_runtime)
target_include_directories(rls_export PUBLIC ${PROJECT_SOURCE_DIR})
rls_target_defaults(rls_export)

# The run's flags are parsed by rlshape-sim's own parser, compiled in (the program has no library).
add_executable(rlshape-export
  main.cc
  run_loader.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/flags.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/run_options.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/demo_folder.cc
  ${PROJECT_SOURCE_DIR}/tools/sim/kernel_choice.cc
)
target_link_libraries(rlshape-export PRIVATE rls_export rls_models rls_env rls_host)
target_include_directories(rlshape-export PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(rlshape-export)
