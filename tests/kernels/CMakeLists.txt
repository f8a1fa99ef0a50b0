# One executable for the kernels label: path dispatch, GEMM, conv2d and the elementwise kernels.
rls_add_test(kernels_tests LABEL kernels
  SOURCES kernel_path_test.cc kernel_table_test.cc gemm_test.cc gemm_small_test.cc conv2d_test.cc
          elementwise_test.cc scratch_query_test.cc scratch_errors_test.cc gemv_test.cc
          im2col_test.cc work_share_test.cc
  LIBS rls_kernels rls_host)
# scratch_query_test.cc reads Table I from models/layer_table.h, which is header only (constants
# and an inline shape): the kernels tests link no models library.
if(RLS_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # UBSan's vptr check needs the typeinfo of every polymorphic class the tests touch, but
  # rls_host (ThreadPool) is built with -fno-rtti; the check itself is of no use here.
  target_compile_options(kernels_tests PRIVATE -fno-sanitize=vptr)
endif()

# The int8 path and the direct convolutions of batch-1 inference.
rls_add_test(kernels_s8_tests LABEL kernels SOURCES s8_kernels_test.cc s16_kernels_test.cc
  direct_f32_test.cc
  LIBS rls_kernels rls_host)
# The tests' own int8 epilogues (float(sum) * scale + bias) must round as the libraries do, which
# are built without FMA contraction (cmake/RlsWarnings.cmake); aarch64 would fuse them otherwise.
target_compile_options(kernels_s8_tests PRIVATE -ffp-contract=off)
