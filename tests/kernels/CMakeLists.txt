# One executable for the kernels label: path dispatch, GEMM, conv2d and the elementwise kernels.
rls_add_test(kernels_tests LABEL kernels
  SOURCES kernel_path_test.cc gemm_test.cc conv2d_test.cc elementwise_test.cc
  LIBS rls_kernels rls_threads)
