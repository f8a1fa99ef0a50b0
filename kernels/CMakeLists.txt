add_library(rls_kernels STATIC
  kernel_path.cc
  kernel_table.cc
  gemm.cc
  gemm_scalar.cc
  gemv.cc
  gemv_scalar.cc
  im2col.cc
  im2col_scalar.cc
  conv2d.cc
  conv2d_plan.cc
  conv2d_scalar.cc
  elementwise.cc
  elementwise_scalar.cc
  quantize.cc
  quantize_scalar.cc
  direct.cc
  direct_s8_scalar.cc
  direct_f32_scalar.cc
  direct_s16.cc
  direct_s16_scalar.cc
)
target_link_libraries(rls_kernels PUBLIC rls_runtime)
rls_embedded_library(rls_kernels)

# Each ISA's code lives in its own file, compiled with that ISA's flags only: the rest of the
# library stays baseline so it runs on any CPU, and the dispatcher reaches these files only after
# cpuid (x86) or the build target (aarch64) said they can run.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i[3-6]86)$")
  set(RLS_AVX2_SOURCES gemm_avx2.cc gemm_small_avx2.cc gemv_avx2.cc im2col_avx2.cc
      elementwise_avx2.cc direct_f32_avx2.cc direct_s16_avx2.cc)
  set(RLS_AVX512_SOURCES gemm_avx512.cc gemm_small_avx512.cc gemv_avx512.cc im2col_avx512.cc
      elementwise_avx512.cc direct_f32_avx512.cc)
  target_sources(rls_kernels PRIVATE ${RLS_AVX2_SOURCES} ${RLS_AVX512_SOURCES}
                 direct_s16_avx512_vnni.cc)
  set_source_files_properties(${RLS_AVX2_SOURCES} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  # GCC 12's _mm512_undefined_ps() initialises a variable with itself, which its own
  # -Wmaybe-uninitialized and -Wuninitialized report in every intrinsic that uses it once the
  # intrinsic is inlined into a shuffle or reduction (GCC bug 105593, fixed in 13).
  set(RLS_AVX512_FLAGS -mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma
      $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized>
      $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-uninitialized>)
  set_source_files_properties(${RLS_AVX512_SOURCES} PROPERTIES COMPILE_OPTIONS
                              "${RLS_AVX512_FLAGS}")
  # Reached only when cpuid also reports AVX512_VNNI (kernel_path.h: cpu_has_avx512_vnni).
  set_source_files_properties(direct_s16_avx512_vnni.cc PROPERTIES COMPILE_OPTIONS
                              "${RLS_AVX512_FLAGS};-mavx512vnni")
  target_compile_definitions(rls_kernels PRIVATE RLS_HAVE_AVX2_KERNELS=1 RLS_HAVE_AVX512_KERNELS=1)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  target_sources(rls_kernels PRIVATE gemm_neon.cc gemm_small_neon.cc gemv_neon.cc im2col_neon.cc elementwise_neon.cc
                 direct_f32_neon.cc direct_s16_neon.cc)
  target_compile_definitions(rls_kernels PRIVATE RLS_HAVE_NEON_KERNELS=1)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^cortex-m(4|7|33|35p|55|85)$")
  # The DSP extension's SIMD32 instructions (SMLAD, SXTB16): the toolchain's -mcpu already
  # enables them (__ARM_FEATURE_DSP). -O2 whatever the build type: at the firmware's -Os GCC
  # spills the tile's accumulators to the stack (measured at far more instructions).
  set(RLS_DSP_SOURCES direct_cortexm_dsp_conv.cc direct_cortexm_dsp_dense.cc)
  target_sources(rls_kernels PRIVATE ${RLS_DSP_SOURCES})
  # quantize_scalar.cc likewise: its per-frame int16 quantisation measured far more instructions
  # at -Os.
  set_source_files_properties(${RLS_DSP_SOURCES} quantize_scalar.cc PROPERTIES COMPILE_OPTIONS
                              "-O2")
  target_compile_definitions(rls_kernels PRIVATE RLS_HAVE_CORTEXM_DSP_KERNELS=1)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^cortex-m(55|85)$")
    # Helium (MVE with floating point: -mcpu=cortex-m55 enables it, __ARM_FEATURE_MVE 3), the
    # cortexm-mve path; -O2 as above.
    set(RLS_MVE_SOURCES direct_s16_cortexm_mve.cc quantize_cortexm_mve.cc)
    target_sources(rls_kernels PRIVATE ${RLS_MVE_SOURCES})
    set_source_files_properties(${RLS_MVE_SOURCES} PROPERTIES COMPILE_OPTIONS "-O2")
    target_compile_definitions(rls_kernels PRIVATE RLS_HAVE_CORTEXM_MVE_KERNELS=1)
  endif()
endif()
