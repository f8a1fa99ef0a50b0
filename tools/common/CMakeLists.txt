# What rlshape-sim, rlshape-export and rlshape-bench share (namespace rls::tools): the flag parser,
# a training run's options and kernel choice, the run directory and its files, loading a trained
# run, the tasks with their pictures (the registry, the sheets), and a task's calibration states
# for the int8 export (the writers and the calibration are rls_export's, models/export/). The
# tools link it; none compiles another's sources.
add_library(rls_tools_common STATIC
  files.cc
  flags.cc
  run_options.cc
  algo_options.cc
  kernel_choice.cc
  run_dir.cc
  run_loader.cc
  task_calibration.cc
  task_stacks.cc
  grid_sheet.cc
  first_person_sheet.cc
  task.cc
  task_registry.cc
  tasks/grid_task.cc
  tasks/map_task.cc
  tasks/external.cc
  external_task.cc
)
target_link_libraries(rls_tools_common PUBLIC rls_export rls_a3c rls_models rls_env rls_env_host
                      rls_kernels rls_runtime rls_host)
target_include_directories(rls_tools_common PUBLIC ${PROJECT_SOURCE_DIR})
rls_target_defaults(rls_tools_common)
