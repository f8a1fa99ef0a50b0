# runtime/host/: the host-only pieces of runtime, never in firmware. The worker pool (std::thread),
# POSIX files with their test-only fault hook (io_faults), the demonstration folders read through
# them, the child process an external simulator runs in, and the allocation counter. The headers
# are included as "runtime/host/...".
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
