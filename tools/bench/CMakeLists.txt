# rlshape-bench: the training step, its GEMMs and one-frame inference timed side by side with
# OpenBLAS (linked here only, when found) and the PyTorch peer (run as a child process), and
# epochs of the real training loop (its options parsed by rlshape-sim's own parser, tools/common).
add_executable(rlshape-bench
  main.cc
  bench_util.cc
  fma_peak.cc
  gemm_cases.cc
  conv_cases.cc
  step_cases.cc
  openblas_sgemm.cc
  openblas_env.cc
  epoch_cases.cc
  serve_cases.cc
  torch_peer.cc
  report.cc
  report_fields.cc
  report_columns.cc
  report_text.cc
  report_json.cc
)
target_link_libraries(rlshape-bench PRIVATE rls_tools_common rls_models rls_env rls_env_host
                                            rls_host)
target_include_directories(rlshape-bench PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(rlshape-bench)
# The default --torch-anchor is the peer script in this folder, tools/bench/torch_dqn_step.py.
target_compile_definitions(rlshape-bench PRIVATE RLS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The peak loops are the only code here built for a specific ISA; fma_peak.cc checks cpuid first.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i[3-6]86)$")
  target_sources(rlshape-bench PRIVATE fma_peak_avx2.cc fma_peak_avx512.cc)
  set_source_files_properties(fma_peak_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(fma_peak_avx512.cc PROPERTIES COMPILE_OPTIONS "-mavx512f")
  target_compile_definitions(rlshape-bench PRIVATE RLS_BENCH_HAVE_AVX2=1 RLS_BENCH_HAVE_AVX512=1)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  target_sources(rlshape-bench PRIVATE fma_peak_neon.cc)
  target_compile_definitions(rlshape-bench PRIVATE RLS_BENCH_HAVE_NEON=1)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # Debian's aarch64-linux-gnu-g++ 12 crashes vectorising a reduction in gemm_cases.cc
    # (internal compiler error in vect_transform_reduction); timing code loses nothing without it.
    set_source_files_properties(gemm_cases.cc PROPERTIES COMPILE_OPTIONS "-fno-tree-vectorize")
  endif()
endif()

# OpenBLAS is a yardstick, never a dependency: without it the OpenBLAS columns print n.a./null.
find_library(RLS_OPENBLAS_LIBRARY NAMES openblas)
if(RLS_OPENBLAS_LIBRARY)
  target_link_libraries(rlshape-bench PRIVATE ${RLS_OPENBLAS_LIBRARY})
  target_compile_definitions(rlshape-bench PRIVATE RLS_BENCH_HAVE_OPENBLAS=1)
  message(STATUS "rlshape-bench: OpenBLAS ${RLS_OPENBLAS_LIBRARY}")
else()
  message(STATUS "rlshape-bench: OpenBLAS not found, its columns will be n.a.")
endif()
