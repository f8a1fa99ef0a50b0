add_library(rls_runtime STATIC
  arena.cc
  block_list.cc
  crc32.cc
  npy_file.cc
  plan.cc
  status.cc
  weight_file.cc
)
# Users include "runtime/status.h", "models/agent.h"...: from the source tree here, and from
# <prefix>/include/rlshape once installed (cmake/RlsInstall.cmake).
target_include_directories(rls_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rlshape>)
# The headers use C++17; a project linking rlshape compiles them as at least that.
target_compile_features(rls_runtime PUBLIC cxx_std_17)
rls_embedded_library(rls_runtime)

if(NOT RLS_FIRMWARE)
  # Host-only pieces: the worker pool (std::thread), POSIX files with their test-only fault hook
  # (io_faults), the demonstration folders read through them, the child process an external
  # simulator runs in, and the allocation counter.
  add_library(rls_host STATIC thread_pool.cc posix_file.cc io_faults.cc demo_folder.cc
                       child_process.cc)
  find_package(Threads REQUIRED)
  target_link_libraries(rls_host PUBLIC rls_runtime Threads::Threads)
  rls_embedded_library(rls_host)

  # An OBJECT library so the replacement allocator is always linked in, never dropped by the linker.
  add_library(rls_heap_guard OBJECT heap_guard.cc)
  target_include_directories(rls_heap_guard PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rlshape>)
  rls_target_defaults(rls_heap_guard)
endif()
