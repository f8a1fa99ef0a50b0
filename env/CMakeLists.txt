add_library(rls_env STATIC
  grid_nav.cc
  digit_font.cc
  digit_renderer.cc
  teacher.cc
  demonstrations.cc
  maze.cc
  maze_teacher.cc
)
target_link_libraries(rls_env PUBLIC rls_runtime)
rls_embedded_library(rls_env)
