rls_add_test(runtime_tests LABEL runtime
  SOURCES arena_test.cc plan_test.cc status_test.cc rng_test.cc crc32_test.cc tensor_test.cc
          heap_guard_test.cc thread_pool_test.cc
  LIBS rls_threads)
