add_library(rls_env STATIC
  grid_nav.cc
  digit_font.cc
  digit_renderer.cc
  teacher.cc
  demonstrations.cc
  maze.cc
  maze_teacher.cc
  nav_map.cc
  builtin_maps.cc
  maze_generator.cc
  first_person_view.cc
  first_person_maze.cc
  first_person_teacher.cc
  teacher_policy.cc
)
target_link_libraries(rls_env PUBLIC rls_runtime)
rls_embedded_library(rls_env)
