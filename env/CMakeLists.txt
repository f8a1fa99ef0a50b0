add_library(rls_env STATIC
  grid_nav.cc
  digit_font.cc
  digit_renderer.cc
  grid_teacher.cc
  grid_demonstrations.cc
  maze.cc
  maze_teacher.cc
  nav_map.cc
  builtin_maps.cc
  maze_generator.cc
  first_person_view.cc
  first_person_maze.cc
  first_person_teacher.cc
  teacher_policy.cc
  external_protocol.cc
)
target_link_libraries(rls_env PUBLIC rls_runtime)
rls_embedded_library(rls_env)

if(NOT RLS_FIRMWARE)
  # Host only: a task simulated by another program over pipes (runtime's ChildProcess).
  add_library(rls_env_host STATIC external_environment.cc)
  target_link_libraries(rls_env_host PUBLIC rls_env rls_host)
  rls_embedded_library(rls_env_host)
endif()
