# rlshape as a library: `cmake --install <build> --prefix P` installs the four product libraries
# (static), their public headers under P/include/rlshape/{runtime,kernels,models,env}/ and a CMake
# package, so that another project does
#   find_package(rlshape CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE rlshape::models rlshape::env)
# and includes "models/agent.h". rlshape::models brings rlshape::kernels and rlshape::runtime.
# Host builds add rlshape::host (runtime/host/: the thread pool and POSIX files; needs Threads) and
# rlshape::heap_guard (an object library: linking it installs the allocation counter of
# runtime/host/heap_guard.h in the program). Tests, tools and benches install nothing.
#
# What the libraries' users see: the include directory and C++17 (rls_runtime's PUBLIC
# properties). Everything else the targets set stays theirs: -fno-exceptions -fno-rtti
# -ffp-contract=off, the SIMD flags of each kernel file and the RLS_HAVE_*_KERNELS definitions
# are PRIVATE, and no public header depends on them (an application may use exceptions; the
# dispatch lives inside the library).
include(CMakePackageConfigHelpers)

set(RLS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/rlshape)
set(RLS_INSTALL_HEADERDIR ${CMAKE_INSTALL_INCLUDEDIR}/rlshape)

set(rls_installed rls_runtime rls_kernels rls_models rls_env)
set_target_properties(rls_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(rls_kernels PROPERTIES EXPORT_NAME kernels)
set_target_properties(rls_models PROPERTIES EXPORT_NAME models)
set_target_properties(rls_env PROPERTIES EXPORT_NAME env)
set(RLS_PACKAGE_HAS_HOST OFF)
if(TARGET rls_host)
  set_target_properties(rls_host PROPERTIES EXPORT_NAME host)
  set_target_properties(rls_heap_guard PROPERTIES EXPORT_NAME heap_guard)
  list(APPEND rls_installed rls_host rls_heap_guard)
  set(RLS_PACKAGE_HAS_HOST ON)
  # The external simulator's environment (env/external_environment.h), over rls_host's process.
  if(TARGET rls_env_host)
    set_target_properties(rls_env_host PROPERTIES EXPORT_NAME env_host)
    list(APPEND rls_installed rls_env_host)
  endif()
endif()

# The same names inside this build, for a project that adds rlshape with add_subdirectory.
foreach(target IN LISTS rls_installed)
  get_target_property(name ${target} EXPORT_NAME)
  add_library(rlshape::${name} ALIAS ${target})
endforeach()

# A sanitizer build's libraries need the sanitizer runtime wherever they are linked.
if(RLS_SANITIZE)
  target_link_options(rls_runtime INTERFACE -fsanitize=address,undefined)
endif()
if(RLS_TSAN)
  target_link_options(rls_runtime INTERFACE -fsanitize=thread)
endif()

install(TARGETS ${rls_installed} EXPORT rlshapeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/rlshape-objects)

# Every header of the four folders (runtime/host/ included: rls_host's) but the kernels' internals:
# the per-ISA vector types and loop templates need that ISA's compiler flags, and the *_internal.h
# are the files' own business. models/export/ (rls_export, the export step's writers) is the
# tools' and is not installed.
foreach(folder runtime kernels models env)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/ DESTINATION ${RLS_INSTALL_HEADERDIR}/${folder}
          FILES_MATCHING PATTERN "*.h"
          PATTERN "*_internal.h" EXCLUDE
          PATTERN "*_loops.h" EXCLUDE
          PATTERN "simd_*.h" EXCLUDE
          PATTERN "gemm_blocked.h" EXCLUDE
          PATTERN "direct_conv_walk.h" EXCLUDE
          PATTERN "gemm_avx512_finish.h" EXCLUDE
          PATTERN "network_layers.h" EXCLUDE
          PATTERN "export" EXCLUDE)
endforeach()

install(EXPORT rlshapeTargets NAMESPACE rlshape:: DESTINATION ${RLS_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rlshapeConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/rlshapeConfig.cmake
                              INSTALL_DESTINATION ${RLS_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the interface, so only the same 0.y is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rlshapeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rlshapeConfig.cmake
              ${PROJECT_BINARY_DIR}/rlshapeConfigVersion.cmake
        DESTINATION ${RLS_INSTALL_CMAKEDIR})
