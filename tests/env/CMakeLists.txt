rls_add_test(env_tests LABEL env
  SOURCES grid_nav_test.cc digit_renderer_test.cc teacher_test.cc maze_test.cc
          external_protocol_test.cc
  LIBS rls_env)
# The navigation tasks beyond the grid: map text and generated mazes, the first-person raycaster
# against a brute-force ray march, the first-person maze and its teacher against a queue BFS.
rls_add_test(env_nav_tests LABEL env
  SOURCES nav_map_test.cc first_person_view_test.cc first_person_maze_test.cc
          first_person_teacher_test.cc maze_nav_map_test.cc
  LIBS rls_env)
