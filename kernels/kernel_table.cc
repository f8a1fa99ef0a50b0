// The constant tables, one per path this build has, and their description.
#include "kernels/kernel_table.h"

#include <cstdio>
#include <cstring>

#include "kernels/direct_f32_internal.h"
#include "kernels/direct_s16_internal.h"
#include "kernels/elementwise_internal.h"
#include "kernels/gemm_internal.h"
#include "kernels/gemv_internal.h"
#include "kernels/im2col_internal.h"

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

constexpr KernelTable kScalarTable = {
    KernelPath::kScalar,
    1,
    1,
    no_gemm_scratch,
    {scalar_gemm_block, kScalarIsa},
    {nullptr, kScalarIsa},
    {internal::f32_gemv_rows_scalar, kScalarIsa},
    {internal::f32_im2col_scalar, kScalarIsa},
    {internal::f32_col2im_add_scalar, kScalarIsa},
    {internal::f32_from_u8_scalar, kScalarIsa},
    {internal::f32_bias_relu_scalar, kScalarIsa},
    {internal::f32_relu_backward_scalar, kScalarIsa},
    {internal::f32_column_sum_scalar, kScalarIsa},
    {internal::f32_centred_rmsprop_scalar, kScalarIsa},
    {internal::f32_conv2d_direct_scalar, kScalarIsa},
    {internal::f32_conv2d_direct_u8_scalar, kScalarIsa},
    {internal::f32_dense_direct_scalar, kScalarIsa},
    {nullptr, kScalarIsa},
    {nullptr, kScalarIsa},
    {nullptr, kScalarIsa},
};

#if defined(RLS_HAVE_AVX2_KERNELS)
constexpr const char* kAvx2Isa = "avx2+fma";
constexpr KernelTable kAvx2Table = {
    KernelPath::kAvx2Fma,
    6,
    16,
    internal::f32_gemm_avx2_worker_scratch_bytes,
    {internal::f32_gemm_avx2_block, kAvx2Isa},
    {internal::f32_gemm_avx2_small, kAvx2Isa},
    {internal::f32_gemv_rows_avx2, kAvx2Isa},
    {internal::f32_im2col_avx2, kAvx2Isa},
    {internal::f32_col2im_add_avx2, kAvx2Isa},
    {internal::f32_from_u8_avx2, kAvx2Isa},
    {internal::f32_bias_relu_avx2, kAvx2Isa},
    {internal::f32_relu_backward_avx2, kAvx2Isa},
    {internal::f32_column_sum_avx2, kAvx2Isa},
    {internal::f32_centred_rmsprop_avx2, kAvx2Isa},
    {internal::f32_conv2d_direct_avx2, kAvx2Isa},
    {internal::f32_conv2d_direct_u8_avx2, kAvx2Isa},
    {internal::f32_dense_direct_avx2, kAvx2Isa},
    {internal::s16s8_gemv_avx2, kAvx2Isa},
    {nullptr, kScalarIsa},
    {nullptr, kScalarIsa},
};
#endif

#if defined(RLS_HAVE_AVX512_KERNELS)
constexpr const char* kAvx512Isa = "avx512";
// The int16 layers use AVX2's micro-kernel unless the CPU also has VNNI (vpdpwssd).
constexpr KernelTable avx512_table(bool vnni) {
  return {
      KernelPath::kAvx512,
      12,
      32,
      internal::f32_gemm_avx512_worker_scratch_bytes,
      {internal::f32_gemm_avx512_block, kAvx512Isa},
      {internal::f32_gemm_avx512_small, kAvx512Isa},
      {internal::f32_gemv_rows_avx512, kAvx512Isa},
      {internal::f32_im2col_avx512, kAvx512Isa},
      {internal::f32_col2im_add_avx512, kAvx512Isa},
      {internal::f32_from_u8_avx512, kAvx512Isa},
      {internal::f32_bias_relu_avx512, kAvx512Isa},
      {internal::f32_relu_backward_avx512, kAvx512Isa},
      {internal::f32_column_sum_avx512, kAvx512Isa},
      {internal::f32_centred_rmsprop_avx512, kAvx512Isa},
      {internal::f32_conv2d_direct_avx512, kAvx512Isa},
      {internal::f32_conv2d_direct_u8_avx512, kAvx512Isa},
      {internal::f32_dense_direct_avx512, kAvx512Isa},
      vnni ? KernelEntry<void (*)(int, int, const int16_t*, const int8_t*,
                                  int32_t*)>{internal::s16s8_gemv_avx512_vnni, "avx512-vnni"}
           : KernelEntry<void (*)(int, int, const int16_t*, const int8_t*,
                                  int32_t*)>{internal::s16s8_gemv_avx2, kAvx2Isa},
      {nullptr, kScalarIsa},
      {nullptr, kScalarIsa},
  };
}
constexpr KernelTable kAvx512Table = avx512_table(false);
constexpr KernelTable kAvx512VnniTable = avx512_table(true);
#endif

#if defined(RLS_HAVE_NEON_KERNELS)
constexpr const char* kNeonIsa = "neon";
constexpr KernelTable kNeonTable = {
    KernelPath::kNeon,
    8,
    12,
    internal::f32_gemm_neon_worker_scratch_bytes,
    {internal::f32_gemm_neon_block, kNeonIsa},
    {internal::f32_gemm_neon_small, kNeonIsa},
    {internal::f32_gemv_rows_neon, kNeonIsa},
    {internal::f32_im2col_neon, kNeonIsa},
    {internal::f32_col2im_add_neon, kNeonIsa},
    {internal::f32_from_u8_neon, kNeonIsa},
    {internal::f32_bias_relu_neon, kNeonIsa},
    {internal::f32_relu_backward_neon, kNeonIsa},
    {internal::f32_column_sum_neon, kNeonIsa},
    {internal::f32_centred_rmsprop_neon, kNeonIsa},
    {internal::f32_conv2d_direct_neon, kNeonIsa},
    {internal::f32_conv2d_direct_u8_neon, kNeonIsa},
    {internal::f32_dense_direct_neon, kNeonIsa},
    {internal::s16s8_gemv_neon, kNeonIsa},
    {nullptr, kScalarIsa},
    {nullptr, kScalarIsa},
};
#endif

#if defined(RLS_HAVE_CORTEXM_DSP_KERNELS)
// The DSP extension has no float SIMD: only the int16 layers have their own code.
constexpr const char* kDspIsa = "cortexm-dsp";
constexpr KernelTable cortexm_dsp_table() {
  KernelTable t = kScalarTable;
  t.path = KernelPath::kCortexMDsp;
  t.s16_conv2d_layer = {internal::s16_conv2d_cortexm_dsp, kDspIsa};
  t.s16_dense_layer = {internal::s16_dense_cortexm_dsp, kDspIsa};
  return t;
}
constexpr KernelTable kCortexMDspTable = cortexm_dsp_table();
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
    default:
      return kScalarTable;
  }
}

const KernelTable& kernel_table() {
  return kernel_table_for(active_kernel_path());
}

void kernel_table_entries(const KernelTable& t, KernelEntryInfo (&out)[kKernelEntryCount]) {
  const KernelEntryInfo entries[kKernelEntryCount] = {
      {"gemm", t.gemm.isa},
      {"gemm_small", t.gemm_small.isa},
      {"gemv", t.gemv_rows.isa},
      {"im2col", t.im2col.isa},
      {"col2im", t.col2im_add.isa},
      {"from_u8", t.from_u8.isa},
      {"bias_relu", t.bias_relu.isa},
      {"relu_backward", t.relu_backward.isa},
      {"column_sum", t.column_sum.isa},
      {"centred_rmsprop", t.centred_rmsprop.isa},
      {"f32_conv2d_direct", t.f32_conv2d_direct.isa},
      {"f32_conv2d_direct_u8", t.f32_conv2d_direct_u8.isa},
      {"f32_dense_direct", t.f32_dense_direct.isa},
      {"s16s8_gemv", t.s16s8_gemv.isa},
      {"s16_conv2d", t.s16_conv2d_layer.fn != nullptr ? t.s16_conv2d_layer.isa : t.s16s8_gemv.isa},
      {"s16_dense", t.s16_dense_layer.fn != nullptr ? t.s16_dense_layer.isa : t.s16s8_gemv.isa},
  };
  for (int i = 0; i < kKernelEntryCount; ++i)
    out[i] = entries[i];
}

int kernel_table_scalar_entries(const KernelTable& t) {
  KernelEntryInfo entries[kKernelEntryCount];
  kernel_table_entries(t, entries);
  int count = 0;
  for (const KernelEntryInfo& e : entries)
    count += std::strcmp(e.isa, kScalarIsa) == 0 ? 1 : 0;
  return count;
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
    if (std::strcmp(e.isa, kScalarIsa) != 0) continue;
    put("%s%s", sep, e.name);
    sep = ", ";
    any = true;
  }
  if (!any) put("%s%s", sep, "none");
  return total;
}

}  // namespace rls::kernels
