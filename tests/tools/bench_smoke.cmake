# Smoke test of rlshape-bench (ctest runs it via `cmake -P`): every case once, with the smallest
# repeat counts, then the JSON must hold the keys BENCHMARKS.md reads. Nothing here looks at a
# time: timings in CI mean nothing, only that each case ran and reported.
#   PROGRAM    the rlshape-bench executable
#   EMULATOR   optional: the cross build's emulator (qemu-aarch64), a list
#   JSON       where the bench writes its figures
cmake_minimum_required(VERSION 3.20)

file(REMOVE "${JSON}")
# The PyTorch case runs through its skip path (--torch-anchor= is empty): CI has no torch, and
# importing it would add seconds to every local test run for nothing the smoke test checks.
execute_process(
  COMMAND ${EMULATOR} "${PROGRAM}" --cases all --repeats 1 --warmup 0 --min-sample-ms 0
          --fma-ms 5 --replay-frames 64 --determinism-steps 1 --epoch-steps 40 --epoch-warmup 1
          --epoch-p-epochs 2 --serve-steps 200
          --torch-anchor= --json "${JSON}"
  RESULT_VARIABLE exit_code OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(shown "exit: ${exit_code}\nstdout: ${out}\nstderr: ${err}")
if(NOT exit_code EQUAL 0)
  message(FATAL_ERROR "rlshape-bench failed\n${shown}")
endif()
if(NOT EXISTS "${JSON}")
  message(FATAL_ERROR "rlshape-bench wrote no ${JSON}\n${shown}")
endif()
file(READ "${JSON}" json)

# Present, possibly null (no FMA path, no AVX-512 or AVX2, no OpenBLAS, no PyTorch).
foreach(key fma_peak_gflops_1t fma_peak_gflops_avx512_1t torch_step_ms_1t torch_step_shaping_ms_1t
        torch_step_ms_2t kernel_path threads train_step_ms_avx2_1t openblas_coretype)
  string(JSON type ERROR_VARIABLE error TYPE "${json}" ${key})
  if(error)
    message(FATAL_ERROR "JSON has no '${key}': ${error}\n${json}")
  endif()
endforeach()
# Measured by rlshape itself, so never null.
foreach(key train_step_ms_1t train_step_ms_2t train_step_shaping_ms_1t inference_ms_1t
        inference_file_f32_ms_1t inference_file_int8_ms_1t step_gflop epoch_s_5x5_1t
        epoch_s_15x15_1t epoch_s_15x15_2t epoch_s_15x15_eps01_1t)
  string(JSON type ERROR_VARIABLE error TYPE "${json}" ${key})
  if(error OR NOT type STREQUAL "NUMBER")
    message(FATAL_ERROR "JSON '${key}' should be a number, is ${type} ${error}\n${json}")
  endif()
endforeach()
string(JSON deterministic ERROR_VARIABLE error GET "${json}" deterministic_across_threads)
if(error OR NOT deterministic STREQUAL "ON")
  message(FATAL_ERROR "2 threads should match 1 thread: deterministic_across_threads = "
                      "${deterministic} ${error}\n${json}")
endif()

# The 15x15 epoch at 2 threads ends where the 1-thread one does.
string(JSON epoch_same ERROR_VARIABLE error GET "${json}" epoch_threads_identical)
if(error OR NOT epoch_same STREQUAL "ON")
  message(FATAL_ERROR "epoch_threads_identical = ${epoch_same} ${error}\n${json}")
endif()
# The grid through rlshape-sim serve (the one built beside the bench) steps as the in-process one.
string(JSON serve_same ERROR_VARIABLE error GET "${json}" serve_identical)
string(JSON serve_type ERROR_VARIABLE error2 TYPE "${json}" serve_steps_per_s)
if(error OR error2 OR NOT serve_same STREQUAL "ON" OR NOT serve_type STREQUAL "NUMBER")
  message(FATAL_ERROR "serve_identical = ${serve_same}, serve_steps_per_s is ${serve_type} "
                      "${error} ${error2}\n${json}")
endif()
# The OpenBLAS pins are gone before OpenBLAS initialises (the bench restarts itself without them).
string(JSON openblas_env ERROR_VARIABLE error GET "${json}" openblas_env)
if(error OR openblas_env MATCHES "still set")
  message(FATAL_ERROR "openblas_env = '${openblas_env}' ${error}")
endif()

string(JSON count ERROR_VARIABLE error LENGTH "${json}" gemm)
if(error OR count LESS 14)
  message(FATAL_ERROR "JSON gemm should list the step's 14 GEMMs, has '${count}' ${error}")
endif()
math(EXPR last "${count} - 1")
foreach(i RANGE ${last})
  foreach(key shape rlshape_gflops openblas_gflops)
    string(JSON type ERROR_VARIABLE error TYPE "${json}" gemm ${i} ${key})
    if(error)
      message(FATAL_ERROR "gemm[${i}] has no '${key}': ${error}")
    endif()
  endforeach()
  string(JSON type TYPE "${json}" gemm ${i} rlshape_gflops)
  if(NOT type STREQUAL "NUMBER")
    message(FATAL_ERROR "gemm[${i}].rlshape_gflops should be a number, is ${type}")
  endif()
endforeach()
