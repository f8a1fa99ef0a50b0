// AVX-512 GEMM, the Goto/BLIS structure of gemm_avx2.cc with a tile sized for 32 ZMM registers:
// op(B) is packed into 32-column micro-panels ([kc][32], zero padded), and a 12x32 register tile
// (24 accumulators, two B vectors, one broadcast) walks down the rows of A, which is read in place
// as in the AVX2 path (with N = 32 or 64 on most DQN shapes, each element of A meets only one or
// two panels, so packing A would cost as much as it saves).
// The tile has 12 rows because each row of A costs one broadcast per 2 FMAs: 14 loads per 24
// FMAs keeps Zen 5's two 512-bit FMA pipes fed from its load ports, and 12 row pointers still fit
// the general registers as 4 bases plus a stride.
// Compiled with -mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma (this file only); reached
// only after cpuid and XGETBV said yes.
#include <immintrin.h>

#include <cstdint>

#include "kernels/gemm_avx512_finish.h"
#include "kernels/gemm_blocked.h"
#include "kernels/gemm_internal.h"

namespace rls::kernels::internal {
namespace {

constexpr int kMr = 12;
constexpr int kNr = 32;
// 256 x 32 floats of B = 32 KB: the micro-panel stays in Zen 5's 48 KB L1 next to a 12-row
// sliver of A.
constexpr int kKcMax = 256;
// The packed B block is half of L2 (256 x 512, 512 KB, on Zen 5's 1 MB L2) so it stays resident
// while the row blocks reuse it; the rows of A per block, re-read once per micro-panel of B, take a
// quarter of L2 beside it (gemm_blocked.h: gemm_nc_from_l2).
constexpr int kBBlockEighthsOfL2 = 4;

// Transposes 16 rows of 16 floats in place: r[i][j] becomes r[j][i].
inline void transpose16x16(__m512 r[16]) {
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  // Pairs of pairs: 4x4 blocks within each 128-bit lane.
  for (int i = 0; i < 16; i += 4) {
    r[i] = _mm512_shuffle_ps(t[i], t[i + 2], 0x44);
    r[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], 0xEE);
    r[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0x44);
    r[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0xEE);
  }
  // 128-bit lanes: first across pairs of 4-row groups, then across pairs of 8-row groups.
  for (int i = 0; i < 4; ++i) {
    t[i] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0x88);
    t[i + 4] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0xDD);
    t[i + 8] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0x88);
    t[i + 12] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0xDD);
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
    r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xDD);
  }
}

// op(B) = B, stored [k][n]: each packed row is 32 consecutive floats of a row of B.
void f32_pack_b_32_avx512(const float* b, int ldb, int kc, int nc, float* out) {
  for (int j0 = 0; j0 < nc; j0 += kNr) {
    const int cols = nc - j0 < kNr ? nc - j0 : kNr;
    const __mmask16 m0 = lanes(cols < 16 ? cols : 16);
    const __mmask16 m1 = lanes(cols > 16 ? cols - 16 : 0);
    const float* src = b + j0;
    float* dst = out + static_cast<ptrdiff_t>(j0) * kc;
    for (int p = 0; p < kc; ++p) {
      const float* row = src + static_cast<ptrdiff_t>(p) * ldb;
      _mm512_store_ps(dst, _mm512_maskz_loadu_ps(m0, row));
      _mm512_store_ps(dst + 16, _mm512_maskz_loadu_ps(m1, row + 16));
      dst += kNr;
    }
  }
}

// op(B) = B^T, B stored [n][k]: 32 rows of B become the 32 columns of a panel, 16x16 at a time.
void f32_pack_bt_32_avx512(const float* b, int ldb, int kc, int nc, float* out) {
  for (int j0 = 0; j0 < nc; j0 += kNr) {
    const int cols = nc - j0 < kNr ? nc - j0 : kNr;
    float* dst = out + static_cast<ptrdiff_t>(j0) * kc;
    int p = 0;
    for (; p + 16 <= kc; p += 16) {
      for (int half = 0; half < 2; ++half) {
        __m512 r[16];
        for (int j = 0; j < 16; ++j) {
          const int col = half * 16 + j;
          r[j] = col < cols ? _mm512_loadu_ps(b + static_cast<ptrdiff_t>(j0 + col) * ldb + p)
                            : _mm512_setzero_ps();
        }
        transpose16x16(r);
        for (int t = 0; t < 16; ++t)
          _mm512_store_ps(dst + (p + t) * kNr + half * 16, r[t]);
      }
    }
    for (; p < kc; ++p) {
      for (int j = 0; j < kNr; ++j)
        dst[p * kNr + j] = j < cols ? b[static_cast<ptrdiff_t>(j0 + j) * ldb + p] : 0.0f;
    }
  }
}

// The register tile: kRows x 32 accumulators, B from the packed panel, A broadcast from memory.
// kRowsContiguous: A(r, p) = a[p * a_cs + r] (trans_a); otherwise A(r, p) = a[r * a_rs + p], the
// twelve rows reached from four base pointers and the row stride. The accumulators are named
// variables, not an array, so that GCC keeps them in registers.
template <int kRows, bool kRowsContiguous, bool kTransposedOut>
void f32_gemm_12x32_avx512(int kc, const float* a, ptrdiff_t a_rs, ptrdiff_t a_cs, const float* bp,
                           float* c, ptrdiff_t ldc, int cols, const TileEpilogue& e) {
  __m512 c00 = _mm512_setzero_ps(), c01 = _mm512_setzero_ps();
  __m512 c10 = _mm512_setzero_ps(), c11 = _mm512_setzero_ps();
  __m512 c20 = _mm512_setzero_ps(), c21 = _mm512_setzero_ps();
  __m512 c30 = _mm512_setzero_ps(), c31 = _mm512_setzero_ps();
  __m512 c40 = _mm512_setzero_ps(), c41 = _mm512_setzero_ps();
  __m512 c50 = _mm512_setzero_ps(), c51 = _mm512_setzero_ps();
  __m512 c60 = _mm512_setzero_ps(), c61 = _mm512_setzero_ps();
  __m512 c70 = _mm512_setzero_ps(), c71 = _mm512_setzero_ps();
  __m512 c80 = _mm512_setzero_ps(), c81 = _mm512_setzero_ps();
  __m512 c90 = _mm512_setzero_ps(), c91 = _mm512_setzero_ps();
  __m512 ca0 = _mm512_setzero_ps(), ca1 = _mm512_setzero_ps();
  __m512 cb0 = _mm512_setzero_ps(), cb1 = _mm512_setzero_ps();
#define RLS_GEMM_ROW(r, ptr)                    \
  if constexpr (kRows > 0x##r) {                \
    const __m512 av = _mm512_set1_ps(*(ptr));   \
    c##r##0 = _mm512_fmadd_ps(av, b0, c##r##0); \
    c##r##1 = _mm512_fmadd_ps(av, b1, c##r##1); \
  }
  if constexpr (kRowsContiguous) {
    const float* ap = a;
#pragma GCC unroll 4
    for (int p = 0; p < kc; ++p) {
      const __m512 b0 = _mm512_load_ps(bp);
      const __m512 b1 = _mm512_load_ps(bp + 16);
      bp += kNr;
      RLS_GEMM_ROW(0, ap + 0)
      RLS_GEMM_ROW(1, ap + 1)
      RLS_GEMM_ROW(2, ap + 2)
      RLS_GEMM_ROW(3, ap + 3)
      RLS_GEMM_ROW(4, ap + 4)
      RLS_GEMM_ROW(5, ap + 5)
      RLS_GEMM_ROW(6, ap + 6)
      RLS_GEMM_ROW(7, ap + 7)
      RLS_GEMM_ROW(8, ap + 8)
      RLS_GEMM_ROW(9, ap + 9)
      RLS_GEMM_ROW(a, ap + 10)
      RLS_GEMM_ROW(b, ap + 11)
      ap += a_cs;
    }
  } else {
    // Rows 3q..3q+2 are base q plus 0, 1 and 2 strides: x86 addressing does the rest.
    const float* a0 = a;
    const float* a3 = a + (kRows > 3 ? 3 * a_rs : 0);
    const float* a6 = a + (kRows > 6 ? 6 * a_rs : 0);
    const float* a9 = a + (kRows > 9 ? 9 * a_rs : 0);
    const ptrdiff_t rs = kRows > 1 ? a_rs : 0;
#pragma GCC unroll 4
    for (int p = 0; p < kc; ++p) {
      const __m512 b0 = _mm512_load_ps(bp);
      const __m512 b1 = _mm512_load_ps(bp + 16);
      bp += kNr;
      RLS_GEMM_ROW(0, a0)
      RLS_GEMM_ROW(1, a0 + rs)
      RLS_GEMM_ROW(2, a0 + 2 * rs)
      RLS_GEMM_ROW(3, a3)
      RLS_GEMM_ROW(4, a3 + rs)
      RLS_GEMM_ROW(5, a3 + 2 * rs)
      RLS_GEMM_ROW(6, a6)
      RLS_GEMM_ROW(7, a6 + rs)
      RLS_GEMM_ROW(8, a6 + 2 * rs)
      RLS_GEMM_ROW(9, a9)
      RLS_GEMM_ROW(a, a9 + rs)
      RLS_GEMM_ROW(b, a9 + 2 * rs)
      ++a0;
      ++a3;
      ++a6;
      ++a9;
    }
  }
#undef RLS_GEMM_ROW

  if constexpr (!kTransposedOut) {
    const __mmask16 m0 = lanes(cols < 16 ? cols : 16);
    const __mmask16 m1 = lanes(cols > 16 ? cols - 16 : 0);
    const float* bias0 = e.last ? e.bias : nullptr;
    const float* bias1 = bias0 != nullptr ? bias0 + 16 : nullptr;
    auto finish = [&](int r, __m512 v0, __m512 v1) {
      float* cr = c + r * ldc;
      const float* mr = e.mask != nullptr ? e.mask + r * e.ldm : nullptr;
      finish_vector(v0, cr, bias0, mr, m0, e);
      if (m1 != 0) finish_vector(v1, cr + 16, bias1, mr != nullptr ? mr + 16 : nullptr, m1, e);
    };
    finish(0, c00, c01);
    if constexpr (kRows > 1) finish(1, c10, c11);
    if constexpr (kRows > 2) finish(2, c20, c21);
    if constexpr (kRows > 3) finish(3, c30, c31);
    if constexpr (kRows > 4) finish(4, c40, c41);
    if constexpr (kRows > 5) finish(5, c50, c51);
    if constexpr (kRows > 6) finish(6, c60, c61);
    if constexpr (kRows > 7) finish(7, c70, c71);
    if constexpr (kRows > 8) finish(8, c80, c81);
    if constexpr (kRows > 9) finish(9, c90, c91);
    if constexpr (kRows > 10) finish(10, ca0, ca1);
    if constexpr (kRows > 11) finish(11, cb0, cb1);
  } else {
    // The tile is of C^T: tile row r is column r of C, tile column t is row t of C. Each half of
    // the tile (16 columns), padded to 16 rows, is transposed in registers; vector t of the
    // result is row t of C with kRows valid lanes, which takes the same epilogue (bias per lane,
    // mask per C row). Gathering the columns from a stored tile cost 32 gathers per k block.
    const __m512 zero = _mm512_setzero_ps();
    const __mmask16 rows_mask = lanes(kRows);
    const float* bias_row = e.last ? e.bias : nullptr;
    auto finish_half = [&](int t0, __m512(&r)[16]) {
      transpose16x16(r);
      const int end = cols - t0 < 16 ? cols - t0 : 16;
      for (int t = 0; t < end; ++t) {
        const int row = t0 + t;
        finish_vector(r[t], c + row * ldc, bias_row,
                      e.mask != nullptr ? e.mask + row * e.ldm : nullptr, rows_mask, e);
      }
    };
    __m512 half0[16] = {c00, c10, c20, c30, c40,  c50,  c60,  c70,
                        c80, c90, ca0, cb0, zero, zero, zero, zero};
    finish_half(0, half0);
    if (cols > 16) {
      __m512 half1[16] = {c01, c11, c21, c31, c41,  c51,  c61,  c71,
                          c81, c91, ca1, cb1, zero, zero, zero, zero};
      finish_half(16, half1);
    }
  }
}

// Whether to block C^T instead of C. Both ways give the same bits (the same FMA chain and k
// blocks per element), so this is purely a speed choice:
// - a short M (fc1 at batch 32: m = 32, n = 512 or 3,136): packing op(B) would cost a sizeable
//   share of the compute, packing op(A) almost nothing; but not below 24 rows, where C^T's
//   32-column panels would be mostly padding (batch-1 inference, out.dW's m = 4);
// - a narrow N (the output layer: n = 4 actions): a 32-column panel would be 7/8 padding, while
//   C^T's rows fill it;
// and neither for a tiny K (out.dX: k = 4), where C^T's transposing epilogue would outweigh it.
// Both cases have m < 64, which bounds the packed width (worker scratch).
bool block_transposed(const GemmShape& s) {
  if (s.k < 16 || s.m >= 64) return false;
  return (s.m >= 24 && s.n >= 2 * s.m) || (s.n < 16 && s.m >= 2 * s.n);
}

// What this path's GEMM differs in from the other paths that read A in place (gemm_blocked.h).
struct Avx512Path {
  static constexpr int kMr = ::rls::kernels::internal::kMr;
  static constexpr int kNr = ::rls::kernels::internal::kNr;
  static constexpr int kKcMax = ::rls::kernels::internal::kKcMax;
  static constexpr int kKcAlign = 16;
  static constexpr int kBBlockEighthsOfL2 = ::rls::kernels::internal::kBBlockEighthsOfL2;
  template <int kRows, bool kRowsContiguous, bool kTransposedOut>
  static constexpr TileKernel kTile = f32_gemm_12x32_avx512<kRows, kRowsContiguous, kTransposedOut>;
  static constexpr auto pack_b = f32_pack_b_32_avx512;
  static constexpr auto pack_bt = f32_pack_bt_32_avx512;
  static constexpr auto block_transposed = ::rls::kernels::internal::block_transposed;
};
using Avx512 = GemmReadingAInPlace<Avx512Path>;

}  // namespace

size_t f32_gemm_avx512_worker_scratch_bytes(const GemmShape& shape) {
  return gemm_worker_scratch_bytes<Avx512>(shape);
}

void f32_gemm_avx512_block(const GemmShape& s, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue, float* scratch) {
  gemm_block<Avx512>(s, a, b, c, epilogue, scratch);
}

}  // namespace rls::kernels::internal
