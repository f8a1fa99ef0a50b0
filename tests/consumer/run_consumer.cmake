# The package test: installs a build of rlshape into a scratch prefix, checks what was installed
# (the public headers, the static libraries, the CMake package and nothing else), then
# configures, builds and runs tests/consumer against that prefix with the build's own generator
# and compiler. Script mode:
#   cmake -DBUILD_DIR=<rlshape build> -DCONSUMER_SOURCE=<tests/consumer> -DWORK_DIR=<scratch>
#         -DGENERATOR=<generator> [-DMAKE_PROGRAM=...] -DCXX_COMPILER=<c++> -DLIBDIR=<lib>
#         [-DBUILD_TYPE=Release] -P run_consumer.cmake
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}${err}")
  endif()
  set(run_output "${out}${err}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

file(GLOB_RECURSE installed RELATIVE ${prefix} ${prefix}/*)
list(LENGTH installed installed_count)
set(headers 0)
set(libraries "")
foreach(file IN LISTS installed)
  if(file MATCHES "^include/rlshape/(runtime|runtime/host|kernels|models|env)/[a-z0-9_]+\\.h$")
    math(EXPR headers "${headers} + 1")
  elseif(file MATCHES "^${LIBDIR}/librls_([a-z_]+)\\.a$")
    list(APPEND libraries ${CMAKE_MATCH_1})
  elseif(NOT file MATCHES "^${LIBDIR}/cmake/rlshape/rlshape[A-Za-z-]*\\.cmake$"
         AND NOT file MATCHES "^${LIBDIR}/rlshape-objects/.*heap_guard\\.cc\\.o(bj)?$")
    message(FATAL_ERROR "installed something that is not the library's: ${file}")
  endif()
endforeach()
foreach(header models/rlshape.h models/agent.h models/protocol.h runtime/environment.h
               runtime/host/heap_guard.h runtime/host/demo_folder.h env/maze.h env/maze_teacher.h
               kernels/kernel_path.h)
  if(NOT EXISTS ${prefix}/include/rlshape/${header})
    message(FATAL_ERROR "${header} was not installed")
  endif()
endforeach()
foreach(internal kernels/simd_avx2.h kernels/gemm_internal.h models/network_layers.h
                 models/export/rlsw_writer.h)
  if(EXISTS ${prefix}/include/rlshape/${internal})
    message(FATAL_ERROR "the internal header ${internal} was installed")
  endif()
endforeach()
list(SORT libraries)
string(REPLACE ";" " " libraries "${libraries}")
if(NOT libraries STREQUAL "env env_host host kernels models runtime")
  message(FATAL_ERROR "installed libraries: ${libraries} (want env env_host host kernels models runtime)")
endif()
message("installed ${installed_count} files: ${headers} headers, librls_{${libraries}}.a")

set(configure ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(MAKE_PROGRAM)
  list(APPEND configure -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
if(BUILD_TYPE)
  list(APPEND configure -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
endif()
run("configuring the consumer" ${configure})
run("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
# Its recorded demonstrations go to a folder it makes under $TMPDIR: the scratch directory.
set(ENV{TMPDIR} ${WORK_DIR})
run("rlshape-consumer" ${WORK_DIR}/build/rlshape-consumer)
file(GLOB left_over ${WORK_DIR}/rlshape-consumer-demos-*)
if(left_over)
  message(FATAL_ERROR "rlshape-consumer left its demonstration folder behind: ${left_over}")
endif()
message("${run_output}")
if(NOT run_output MATCHES "rlshape-consumer: PASS")
  message(FATAL_ERROR "rlshape-consumer exited 0 without its PASS line")
endif()
