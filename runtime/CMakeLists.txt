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
  # The host-only library, rls_host, and the allocation counter: runtime/host/.
  add_subdirectory(host)
endif()
