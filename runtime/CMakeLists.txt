add_library(rls_runtime STATIC
  arena.cc
  block_list.cc
  crc32.cc
  plan.cc
  status.cc
  weight_file.cc
)
target_include_directories(rls_runtime PUBLIC ${PROJECT_SOURCE_DIR})
rls_embedded_library(rls_runtime)

if(NOT RLS_FIRMWARE)
  # Host-only pieces: the worker pool (std::thread), POSIX files and the allocation counter.
  add_library(rls_host STATIC thread_pool.cc posix_file.cc)
  find_package(Threads REQUIRED)
  target_link_libraries(rls_host PUBLIC rls_runtime Threads::Threads)
  rls_embedded_library(rls_host)
  add_library(rls_threads ALIAS rls_host)

  # An OBJECT library so the replacement allocator is always linked in, never dropped by the linker.
  add_library(rls_heap_guard OBJECT heap_guard.cc)
  target_include_directories(rls_heap_guard PUBLIC ${PROJECT_SOURCE_DIR})
  rls_target_defaults(rls_heap_guard)
endif()
