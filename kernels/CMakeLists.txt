add_library(rls_kernels STATIC
  kernel_path.cc
)
target_link_libraries(rls_kernels PUBLIC rls_runtime)
rls_embedded_library(rls_kernels)
