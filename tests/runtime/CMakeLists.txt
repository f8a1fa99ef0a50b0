rls_add_test(runtime_tests LABEL runtime
  SOURCES arena_test.cc block_list_test.cc plan_test.cc plan_phases_test.cc status_test.cc rng_test.cc crc32_test.cc tensor_test.cc
          heap_guard_test.cc thread_pool_test.cc
  LIBS rls_host)

# The weight file reader, fed by the export step's writer (models/export/, a host library).
if(TARGET rls_export)
  rls_add_test(weight_file_tests LABEL runtime SOURCES weight_file_test.cc LIBS rls_export rls_host)
endif()

# The .npy reader and writer, on files the test writes into a temporary folder.
rls_add_test(npy_file_tests LABEL runtime SOURCES npy_file_test.cc LIBS rls_host)

# Demonstration folders (frames.npy, actions.npy, episode_starts.npy) written, checked and loaded
# in a temporary folder.
rls_add_test(demo_folder_tests LABEL runtime TIMEOUT 120 SOURCES demo_folder_test.cc LIBS rls_host)
