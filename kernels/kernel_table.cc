// The constant tables, one per path this build has, and their description.
#include "kernels/kernel_table.h"

#include <cstdio>
#include <cstring>

#include "kernels/cortexm_mve_internal.h"
#include "kernels/direct_f32_internal.h"
#include "kernels/direct_s16_internal.h"
#include "kernels/direct_s8_internal.h"
#include "kernels/elementwise_internal.h"
#include "kernels/gemm_internal.h"
#include "kernels/gemv_internal.h"
#include "kernels/im2col_internal.h"
#include "kernels/quantize_internal.h"

namespace rls::kernels {
namespace {

constexpr const char* kScalarIsa = "scalar";

size_t no_gemm_scratch(const GemmShape&) {
  return 0;
}

void scalar_gemm_block(const GemmShape& s, const float* a, const float* b, float* c,
                       const GemmEpilogue& e, float*) {
  internal::f32_gemm_scalar_block(s, a, b, c, e);
}

// The reference everywhere, and the portable code of the entries that have no SIMD version: each
// SIMD table starts from this one and replaces what it has code for, so an entry it does not
// replace is labelled "scalar" in its description rather than missing.
constexpr KernelTable scalar_table() {
  KernelTable t{};
  t.path = KernelPath::kScalar;
  t.gemm_mr = 1;
  t.gemm_nr = 1;
  t.gemm_worker_scratch = no_gemm_scratch;
  t.gemm = {scalar_gemm_block, kScalarIsa};
  t.gemm_small = {nullptr, kScalarIsa};
  t.gemv_rows = {internal::f32_gemv_rows_scalar, kScalarIsa};
  t.im2col = {internal::f32_im2col_scalar, kScalarIsa};
  t.im2col_u8 = {internal::f32_im2col_u8_scalar, kScalarIsa};
  t.col2im_add = {internal::f32_col2im_add_scalar, kScalarIsa};
  t.from_u8 = {internal::f32_from_u8_scalar, kScalarIsa};
  t.bias_relu = {internal::f32_bias_relu_scalar, kScalarIsa};
  t.relu_backward = {internal::f32_relu_backward_scalar, kScalarIsa};
  t.column_sum = {internal::f32_column_sum_scalar, kScalarIsa};
  t.centred_rmsprop = {internal::f32_centred_rmsprop_scalar, kScalarIsa};
  t.f32_conv2d_direct = {internal::f32_conv2d_direct_scalar, kScalarIsa};
  t.f32_conv2d_direct_u8 = {internal::f32_conv2d_direct_u8_scalar, kScalarIsa};
  t.f32_dense_direct = {internal::f32_dense_direct_scalar, kScalarIsa};
  t.s16s8_gemv = {nullptr, kScalarIsa};
  t.s16_conv2d = {internal::s16_conv2d_reference_layer, kScalarIsa};
  t.s16_dense = {internal::s16_dense_reference_layer, kScalarIsa};
  t.s16_quantize = {internal::s16_quantize_dynamic_scalar, kScalarIsa};
  t.s16_widen_u8 = {internal::s16_widen_u8_scalar, kScalarIsa};
  t.s8_conv2d = {internal::s8_conv2d_direct_scalar, kScalarIsa};
  t.s8w_conv2d = {internal::s8w_conv2d_direct_scalar, kScalarIsa};
  t.s8w_dense = {internal::s8w_dense_direct_scalar, kScalarIsa};
  return t;
}
constexpr KernelTable kScalarTable = scalar_table();

// The host SIMD paths run the int16 layers as portable loops (gathering each patch into a row)
// around their own s16s8_gemv micro-kernel.
constexpr KernelTable with_s16s8_gemv(KernelTable t, S16s8GemvFn gemv, const char* isa) {
  t.s16s8_gemv = {gemv, isa};
  t.s16_conv2d = {internal::s16_conv2d_gathered, kScalarIsa};
  t.s16_dense = {internal::s16_dense_gathered, kScalarIsa};
  return t;
}

#if defined(RLS_HAVE_AVX2_KERNELS)
constexpr const char* kAvx2Isa = "avx2+fma";
constexpr KernelTable avx2_table() {
  KernelTable t = kScalarTable;
  t.path = KernelPath::kAvx2Fma;
  t.gemm_mr = 6;
  t.gemm_nr = 16;
  t.gemm_worker_scratch = internal::f32_gemm_avx2_worker_scratch_bytes;
  t.gemm = {internal::f32_gemm_avx2_block, kAvx2Isa};
  t.gemm_small = {internal::f32_gemm_avx2_small, kAvx2Isa};
  t.gemv_rows = {internal::f32_gemv_rows_avx2, kAvx2Isa};
  t.im2col = {internal::f32_im2col_avx2, kAvx2Isa};
  t.im2col_u8 = {internal::f32_im2col_u8_avx2, kAvx2Isa};
  t.col2im_add = {internal::f32_col2im_add_avx2, kAvx2Isa};
  t.from_u8 = {internal::f32_from_u8_avx2, kAvx2Isa};
  t.bias_relu = {internal::f32_bias_relu_avx2, kAvx2Isa};
  t.relu_backward = {internal::f32_relu_backward_avx2, kAvx2Isa};
  t.column_sum = {internal::f32_column_sum_avx2, kAvx2Isa};
  t.centred_rmsprop = {internal::f32_centred_rmsprop_avx2, kAvx2Isa};
  t.f32_conv2d_direct = {internal::f32_conv2d_direct_avx2, kAvx2Isa};
  t.f32_conv2d_direct_u8 = {internal::f32_conv2d_direct_u8_avx2, kAvx2Isa};
  t.f32_dense_direct = {internal::f32_dense_direct_avx2, kAvx2Isa};
  return with_s16s8_gemv(t, internal::s16s8_gemv_avx2, kAvx2Isa);
}
constexpr KernelTable kAvx2Table = avx2_table();
#endif

#if defined(RLS_HAVE_AVX512_KERNELS)
constexpr const char* kAvx512Isa = "avx512";
// The int16 layers use AVX2's micro-kernel unless the CPU also has VNNI (vpdpwssd).
constexpr KernelTable avx512_table(bool vnni) {
  KernelTable t = kScalarTable;
  t.path = KernelPath::kAvx512;
  t.gemm_mr = 12;
  t.gemm_nr = 32;
  t.gemm_worker_scratch = internal::f32_gemm_avx512_worker_scratch_bytes;
  t.gemm = {internal::f32_gemm_avx512_block, kAvx512Isa};
  t.gemm_small = {internal::f32_gemm_avx512_small, kAvx512Isa};
  t.gemv_rows = {internal::f32_gemv_rows_avx512, kAvx512Isa};
  t.im2col = {internal::f32_im2col_avx512, kAvx512Isa};
  t.im2col_u8 = {internal::f32_im2col_u8_avx512, kAvx512Isa};
  t.col2im_add = {internal::f32_col2im_add_avx512, kAvx512Isa};
  t.from_u8 = {internal::f32_from_u8_avx512, kAvx512Isa};
  t.bias_relu = {internal::f32_bias_relu_avx512, kAvx512Isa};
  t.relu_backward = {internal::f32_relu_backward_avx512, kAvx512Isa};
  t.column_sum = {internal::f32_column_sum_avx512, kAvx512Isa};
  t.centred_rmsprop = {internal::f32_centred_rmsprop_avx512, kAvx512Isa};
  t.f32_conv2d_direct = {internal::f32_conv2d_direct_avx512, kAvx512Isa};
  t.f32_conv2d_direct_u8 = {internal::f32_conv2d_direct_u8_avx512, kAvx512Isa};
  t.f32_dense_direct = {internal::f32_dense_direct_avx512, kAvx512Isa};
  return vnni ? with_s16s8_gemv(t, internal::s16s8_gemv_avx512_vnni, "avx512-vnni")
              : with_s16s8_gemv(t, internal::s16s8_gemv_avx2, kAvx2Isa);
}
constexpr KernelTable kAvx512Table = avx512_table(false);
constexpr KernelTable kAvx512VnniTable = avx512_table(true);
#endif

#if defined(RLS_HAVE_NEON_KERNELS)
constexpr const char* kNeonIsa = "neon";
constexpr KernelTable neon_table() {
  KernelTable t = kScalarTable;
  t.path = KernelPath::kNeon;
  t.gemm_mr = 8;
  t.gemm_nr = 12;
  t.gemm_worker_scratch = internal::f32_gemm_neon_worker_scratch_bytes;
  t.gemm = {internal::f32_gemm_neon_block, kNeonIsa};
  t.gemm_small = {internal::f32_gemm_neon_small, kNeonIsa};
  t.gemv_rows = {internal::f32_gemv_rows_neon, kNeonIsa};
  t.im2col = {internal::f32_im2col_neon, kNeonIsa};
  t.im2col_u8 = {internal::f32_im2col_u8_neon, kNeonIsa};
  t.col2im_add = {internal::f32_col2im_add_neon, kNeonIsa};
  t.from_u8 = {internal::f32_from_u8_neon, kNeonIsa};
  t.bias_relu = {internal::f32_bias_relu_neon, kNeonIsa};
  t.relu_backward = {internal::f32_relu_backward_neon, kNeonIsa};
  t.column_sum = {internal::f32_column_sum_neon, kNeonIsa};
  t.centred_rmsprop = {internal::f32_centred_rmsprop_neon, kNeonIsa};
  t.f32_conv2d_direct = {internal::f32_conv2d_direct_neon, kNeonIsa};
  t.f32_conv2d_direct_u8 = {internal::f32_conv2d_direct_u8_neon, kNeonIsa};
  t.f32_dense_direct = {internal::f32_dense_direct_neon, kNeonIsa};
  return with_s16s8_gemv(t, internal::s16s8_gemv_neon, kNeonIsa);
}
constexpr KernelTable kNeonTable = neon_table();
#endif

#if defined(RLS_HAVE_CORTEXM_DSP_KERNELS)
// The DSP extension has no float SIMD: only the int16 layers have their own code.
constexpr const char* kDspIsa = "cortexm-dsp";
constexpr KernelTable cortexm_dsp_table() {
  KernelTable t = kScalarTable;
  t.path = KernelPath::kCortexMDsp;
  t.s16_conv2d = {internal::s16_conv2d_cortexm_dsp, kDspIsa};
  t.s16_dense = {internal::s16_dense_cortexm_dsp, kDspIsa};
  return t;
}
constexpr KernelTable kCortexMDspTable = cortexm_dsp_table();
#endif

#if defined(RLS_HAVE_CORTEXM_MVE_KERNELS)
// Helium: the int8 network's inference entries (the int16 layers, the activations' quantisation
// and the frame's widening); the training entries stay scalar, as on the DSP path.
constexpr const char* kMveIsa = "cortexm-mve";
constexpr KernelTable cortexm_mve_table() {
  KernelTable t = kScalarTable;
  t.path = KernelPath::kCortexMMve;
  t.s16_conv2d = {internal::s16_conv2d_cortexm_mve, kMveIsa};
  t.s16_dense = {internal::s16_dense_cortexm_mve, kMveIsa};
  t.s16_quantize = {internal::s16_quantize_dynamic_cortexm_mve, kMveIsa};
  t.s16_widen_u8 = {internal::s16_widen_u8_cortexm_mve, kMveIsa};
  return t;
}
constexpr KernelTable kCortexMMveTable = cortexm_mve_table();
#endif

}  // namespace

const KernelTable& kernel_table_for(KernelPath path) {
  switch (path) {
#if defined(RLS_HAVE_AVX2_KERNELS)
    case KernelPath::kAvx2Fma:
      return kAvx2Table;
#endif
#if defined(RLS_HAVE_AVX512_KERNELS)
    case KernelPath::kAvx512:
      return cpu_has_avx512_vnni() ? kAvx512VnniTable : kAvx512Table;
#endif
#if defined(RLS_HAVE_NEON_KERNELS)
    case KernelPath::kNeon:
      return kNeonTable;
#endif
#if defined(RLS_HAVE_CORTEXM_DSP_KERNELS)
    case KernelPath::kCortexMDsp:
      return kCortexMDspTable;
#endif
#if defined(RLS_HAVE_CORTEXM_MVE_KERNELS)
    case KernelPath::kCortexMMve:
      return kCortexMMveTable;
#endif
    default:
      return kScalarTable;
  }
}

const KernelTable& kernel_table() {
  return kernel_table_for(active_kernel_path());
}

void kernel_table_entries(const KernelTable& t, KernelEntryInfo (&out)[kKernelEntryCount]) {
  int i = 0;
#define RLS_KERNEL_ENTRY_INFO(field, name, Fn) out[i++] = {name, t.field.isa};
  RLS_KERNEL_ENTRIES(RLS_KERNEL_ENTRY_INFO)
#undef RLS_KERNEL_ENTRY_INFO
}

int kernel_table_describe(const KernelTable& t, char* out, size_t size) {
  if (out == nullptr || size == 0) return 0;
  KernelEntryInfo entries[kKernelEntryCount];
  kernel_table_entries(t, entries);
  size_t used = 0;
  int total = 0;
  // Appends as snprintf would, counting what did not fit.
  auto put = [&](const char* format, const char* a, const char* b) {
    const int n = std::snprintf(out + used, size - used, format, a, b);
    if (n < 0) return;
    total += n;
    used += static_cast<size_t>(n) < size - used ? static_cast<size_t>(n) : size - used - 1;
  };
  char tile[32];
  std::snprintf(tile, sizeof tile, "%dx%d", t.gemm_mr, t.gemm_nr);
  put("%s: gemm %s", kernel_path_name(t.path), tile);
  put(" %s%s", t.gemm.isa, "");
  for (int i = 1; i < kKernelEntryCount; ++i)
    put(", %s %s", entries[i].name, entries[i].isa);
  if (t.path == KernelPath::kScalar) return total;
  const char* sep = "; scalar entries: ";
  bool any = false;
  for (const KernelEntryInfo& e : entries) {
    if (std::strcmp(e.isa, kernel_path_name(KernelPath::kScalar)) != 0) continue;
    put("%s%s", sep, e.name);
    sep = ", ";
    any = true;
  }
  if (!any) put("%s%s", sep, "none");
  return total;
}

}  // namespace rls::kernels
