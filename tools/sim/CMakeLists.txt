add_executable(rlshape-sim
  main.cc
  run_identity.cc
  run_summary.cc
  experiment_collect.cc
  image_io.cc
  grid_sheet.cc
  first_person_sheet.cc
  maze_command.cc
  render_command.cc
  train_command.cc
  plan_command.cc
  experiment.cc
  experiment_command.cc
  experiment_runs.cc
  experiment_jobs.cc
  svg_plot.cc
  eval_command.cc
  demo_command.cc
  record_command.cc
  demo_run.cc
  $<TARGET_OBJECTS:rls_heap_guard>
)
target_link_libraries(rlshape-sim PRIVATE rls_tools_common rls_models rls_env rls_host)
target_include_directories(rlshape-sim PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(rlshape-sim)
