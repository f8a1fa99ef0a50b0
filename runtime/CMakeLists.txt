add_library(rls_runtime STATIC
  arena.cc
  crc32.cc
  plan.cc
  status.cc
)
target_include_directories(rls_runtime PUBLIC ${PROJECT_SOURCE_DIR})
rls_embedded_library(rls_runtime)

if(NOT RLS_FIRMWARE)
  # Host-only pieces: the worker pool (std::thread) and the allocation counter.
  add_library(rls_threads STATIC thread_pool.cc)
  target_link_libraries(rls_threads PUBLIC rls_runtime)
  find_package(Threads REQUIRED)
  target_link_libraries(rls_threads PUBLIC Threads::Threads)
  rls_embedded_library(rls_threads)

  # An OBJECT library so the replacement allocator is always linked in, never dropped by the linker.
  add_library(rls_heap_guard OBJECT heap_guard.cc)
  target_include_directories(rls_heap_guard PUBLIC ${PROJECT_SOURCE_DIR})
  rls_target_defaults(rls_heap_guard)
endif()
