rls_add_test(env_tests LABEL env
  SOURCES grid_nav_test.cc digit_renderer_test.cc teacher_test.cc maze_test.cc
  LIBS rls_env)
