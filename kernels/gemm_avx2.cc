// AVX2+FMA GEMM, Goto/BLIS structure: C is computed in NC-column by KC-deep blocks; each block of
// op(B) is packed into 16-column micro-panels ([kc][16], zero padded) that stay in L1 while a 6x16
// register tile walks down the rows of A. A is read in place with two stride layouts (k-contiguous
// rows, or rows contiguous for trans_a): on the DQN shapes, packing A would cost a measurable
// share of the compute for conv1 (N=32) and buys nothing the prefetchers do not already give.
// Compiled with -mavx2 -mfma (this file only); reached only after cpuid said yes.
#include <immintrin.h>

#include <cstdint>

#include "kernels/gemm_blocked.h"
#include "kernels/gemm_internal.h"

namespace rls::kernels::internal {
namespace {

constexpr int kMr = 6;
constexpr int kNr = 16;
// 320 x 16 floats of B = 20 KB: the micro-panel plus a 6 x 320 sliver of A fit in a 32-48 KB L1.
constexpr int kKcMax = 320;
// The packed B block is 5/8 of L2 (320 x 512, 640 KB, on a 1 MB L2) so it stays resident while
// the row blocks reuse it; the rows of A per block, re-read once per micro-panel of B, take a
// quarter of L2 beside it (gemm_blocked.h: gemm_nc_from_l2).
constexpr int kBBlockEighthsOfL2 = 5;

alignas(32) const int32_t kLaneMask[16] = {-1, -1, -1, -1, -1, -1, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0};

// Lanes [0, count) set, count in [0, 8].
inline __m256i lane_mask(int count) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kLaneMask + 8 - count));
}

// Transposes 8 rows of 8 floats in place: r[i][j] becomes r[j][i].
inline void transpose8x8(__m256 r[8]) {
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]);
  const __m256 t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]);
  const __m256 t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]);
  const __m256 t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]);
  const __m256 t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44);
  const __m256 u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44);
  const __m256 u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
  const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44);
  const __m256 u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
  const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44);
  const __m256 u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
  r[0] = _mm256_permute2f128_ps(u0, u4, 0x20);
  r[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
  r[2] = _mm256_permute2f128_ps(u2, u6, 0x20);
  r[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
  r[4] = _mm256_permute2f128_ps(u0, u4, 0x31);
  r[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
  r[6] = _mm256_permute2f128_ps(u2, u6, 0x31);
  r[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
}

// op(B) = B, stored [k][n]: each packed row is 16 consecutive floats of a row of B.
void f32_pack_b_16_avx2(const float* b, int ldb, int kc, int nc, float* out) {
  for (int j0 = 0; j0 < nc; j0 += kNr) {
    const int cols = nc - j0 < kNr ? nc - j0 : kNr;
    const float* src = b + j0;
    float* dst = out + static_cast<ptrdiff_t>(j0) * kc;
    if (cols == kNr) {
      for (int p = 0; p < kc; ++p) {
        const float* row = src + static_cast<ptrdiff_t>(p) * ldb;
        _mm256_store_ps(dst, _mm256_loadu_ps(row));
        _mm256_store_ps(dst + 8, _mm256_loadu_ps(row + 8));
        dst += kNr;
      }
    } else {
      const __m256i m0 = lane_mask(cols < 8 ? cols : 8);
      const __m256i m1 = lane_mask(cols > 8 ? cols - 8 : 0);
      for (int p = 0; p < kc; ++p) {
        const float* row = src + static_cast<ptrdiff_t>(p) * ldb;
        _mm256_store_ps(dst, _mm256_maskload_ps(row, m0));
        _mm256_store_ps(dst + 8, _mm256_maskload_ps(row + 8, m1));
        dst += kNr;
      }
    }
  }
}

// op(B) = B^T, B stored [n][k]: 16 rows of B become the 16 columns of a panel, by 8x8 transposes.
void f32_pack_bt_16_avx2(const float* b, int ldb, int kc, int nc, float* out) {
  for (int j0 = 0; j0 < nc; j0 += kNr) {
    const int cols = nc - j0 < kNr ? nc - j0 : kNr;
    float* dst = out + static_cast<ptrdiff_t>(j0) * kc;
    const float* rows[kNr];
    for (int j = 0; j < kNr; ++j) {
      // Padding columns reread the first row; they are overwritten with zeros below.
      rows[j] = b + static_cast<ptrdiff_t>(j0 + (j < cols ? j : 0)) * ldb;
    }
    int p = 0;
    for (; p + 8 <= kc; p += 8) {
      for (int half = 0; half < 2; ++half) {
        __m256 r[8];
        for (int j = 0; j < 8; ++j) {
          const int col = half * 8 + j;
          r[j] = col < cols ? _mm256_loadu_ps(rows[col] + p) : _mm256_setzero_ps();
        }
        transpose8x8(r);
        for (int t = 0; t < 8; ++t)
          _mm256_store_ps(dst + (p + t) * kNr + half * 8, r[t]);
      }
    }
    for (; p < kc; ++p) {
      for (int j = 0; j < kNr; ++j)
        dst[p * kNr + j] = j < cols ? rows[j][p] : 0.0f;
    }
  }
}

// The register tile: kRows x 16 accumulators (12 ymm at kRows = 6), B from the packed panel,
// A broadcast from memory. kRowsContiguous: A(r, p) = a[p * a_cs + r] (trans_a);
// otherwise A(r, p) = a[r * a_rs + p]. The accumulators are named variables, not an array: GCC
// keeps an array of __m256 on the stack and spills it on every iteration.
template <int kRows, bool kRowsContiguous, bool kTransposedOut>
void f32_gemm_6x16_avx2_fma(int kc, const float* a, ptrdiff_t a_rs, ptrdiff_t a_cs, const float* bp,
                            float* c, ptrdiff_t ldc, int cols, const TileEpilogue& e) {
  __m256 c00 = _mm256_setzero_ps(), c01 = _mm256_setzero_ps();
  __m256 c10 = _mm256_setzero_ps(), c11 = _mm256_setzero_ps();
  __m256 c20 = _mm256_setzero_ps(), c21 = _mm256_setzero_ps();
  __m256 c30 = _mm256_setzero_ps(), c31 = _mm256_setzero_ps();
  __m256 c40 = _mm256_setzero_ps(), c41 = _mm256_setzero_ps();
  __m256 c50 = _mm256_setzero_ps(), c51 = _mm256_setzero_ps();
  // Row r of the tile at step p: rows contiguous (trans_a) walk one pointer by a_cs; otherwise
  // six row pointers share one index.
  const float* a0 = a;
  const float* a1 = a + (kRows > 1 ? a_rs : 0);
  const float* a2 = a + (kRows > 2 ? 2 * a_rs : 0);
  const float* a3 = a + (kRows > 3 ? 3 * a_rs : 0);
  const float* a4 = a + (kRows > 4 ? 4 * a_rs : 0);
  const float* a5 = a + (kRows > 5 ? 5 * a_rs : 0);
#define RLS_GEMM_ROW(r, ptr)                    \
  if constexpr (kRows > r) {                    \
    const __m256 av = _mm256_broadcast_ss(ptr); \
    c##r##0 = _mm256_fmadd_ps(av, b0, c##r##0); \
    c##r##1 = _mm256_fmadd_ps(av, b1, c##r##1); \
  }
  if constexpr (kRowsContiguous) {
#pragma GCC unroll 4
    for (int p = 0; p < kc; ++p) {
      const __m256 b0 = _mm256_load_ps(bp);
      const __m256 b1 = _mm256_load_ps(bp + 8);
      bp += kNr;
      RLS_GEMM_ROW(0, a0 + 0)
      RLS_GEMM_ROW(1, a0 + 1)
      RLS_GEMM_ROW(2, a0 + 2)
      RLS_GEMM_ROW(3, a0 + 3)
      RLS_GEMM_ROW(4, a0 + 4)
      RLS_GEMM_ROW(5, a0 + 5)
      a0 += a_cs;
    }
  } else {
#pragma GCC unroll 4
    for (int p = 0; p < kc; ++p) {
      const __m256 b0 = _mm256_load_ps(bp);
      const __m256 b1 = _mm256_load_ps(bp + 8);
      bp += kNr;
      RLS_GEMM_ROW(0, a0 + p)
      RLS_GEMM_ROW(1, a1 + p)
      RLS_GEMM_ROW(2, a2 + p)
      RLS_GEMM_ROW(3, a3 + p)
      RLS_GEMM_ROW(4, a4 + p)
      RLS_GEMM_ROW(5, a5 + p)
    }
  }
#undef RLS_GEMM_ROW

  const __m256 alpha = _mm256_set1_ps(e.alpha);
  const __m256 beta = _mm256_set1_ps(e.beta);
  const __m256 zero = _mm256_setzero_ps();
  const bool full = cols == kNr;
  const __m256i m0 = lane_mask(cols < 8 ? cols : 8);
  const __m256i m1 = lane_mask(cols > 8 ? cols - 8 : 0);
  const bool add_bias = e.last && e.bias != nullptr;
  __m256 bias0 = zero;
  __m256 bias1 = zero;
  if (add_bias) {
    bias0 = full ? _mm256_loadu_ps(e.bias) : _mm256_maskload_ps(e.bias, m0);
    bias1 = full ? _mm256_loadu_ps(e.bias + 8) : _mm256_maskload_ps(e.bias + 8, m1);
  }
  // One row of the tile through the epilogue, in the reference's order: alpha * acc + beta * C,
  // + bias, ReLU, mask.
  auto finish = [&](int r, __m256 v0, __m256 v1) {
    float* cr = c + r * ldc;
    v0 = _mm256_mul_ps(alpha, v0);
    v1 = _mm256_mul_ps(alpha, v1);
    if (e.load_c) {
      const __m256 o0 = full ? _mm256_loadu_ps(cr) : _mm256_maskload_ps(cr, m0);
      const __m256 o1 = full ? _mm256_loadu_ps(cr + 8) : _mm256_maskload_ps(cr + 8, m1);
      v0 = _mm256_fmadd_ps(beta, o0, v0);
      v1 = _mm256_fmadd_ps(beta, o1, v1);
    }
    if (e.last) {
      if (add_bias) {
        v0 = _mm256_add_ps(v0, bias0);
        v1 = _mm256_add_ps(v1, bias1);
      }
      if (e.relu) {
        // max(v, 0) returns the second operand for NaN, as the reference's v > 0 ? v : 0 does.
        v0 = _mm256_max_ps(v0, zero);
        v1 = _mm256_max_ps(v1, zero);
      }
      if (e.mask != nullptr) {
        const float* mr = e.mask + r * e.ldm;
        const __m256 k0 = full ? _mm256_loadu_ps(mr) : _mm256_maskload_ps(mr, m0);
        const __m256 k1 = full ? _mm256_loadu_ps(mr + 8) : _mm256_maskload_ps(mr + 8, m1);
        v0 = _mm256_and_ps(v0, _mm256_cmp_ps(k0, zero, _CMP_GT_OQ));
        v1 = _mm256_and_ps(v1, _mm256_cmp_ps(k1, zero, _CMP_GT_OQ));
      }
    }
    if (full) {
      _mm256_storeu_ps(cr, v0);
      _mm256_storeu_ps(cr + 8, v1);
    } else {
      _mm256_maskstore_ps(cr, m0, v0);
      _mm256_maskstore_ps(cr + 8, m1, v1);
    }
  };
  if constexpr (!kTransposedOut) {
    finish(0, c00, c01);
    if constexpr (kRows > 1) finish(1, c10, c11);
    if constexpr (kRows > 2) finish(2, c20, c21);
    if constexpr (kRows > 3) finish(3, c30, c31);
    if constexpr (kRows > 4) finish(4, c40, c41);
    if constexpr (kRows > 5) finish(5, c50, c51);
  } else {
    (void)finish;
    // The tile is of C^T: tile row r is column r of C, tile column t is row t of C. Two 8x8
    // transposes turn the accumulators into C rows of kRows valid lanes, which then take the
    // same epilogue operations as the direct layout (bias per lane, mask per C row).
    const __m256i rows_mask = lane_mask(kRows);
    const __m256 bias_row = add_bias ? _mm256_maskload_ps(e.bias, rows_mask) : _mm256_setzero_ps();
    auto store_row = [&](int t, __m256 v) {
      float* cr = c + t * ldc;
      v = _mm256_mul_ps(alpha, v);
      if (e.load_c) v = _mm256_fmadd_ps(beta, _mm256_maskload_ps(cr, rows_mask), v);
      if (e.last) {
        if (add_bias) v = _mm256_add_ps(v, bias_row);
        if (e.relu) v = _mm256_max_ps(v, zero);
        if (e.mask != nullptr) {
          const __m256 k = _mm256_maskload_ps(e.mask + t * e.ldm, rows_mask);
          v = _mm256_and_ps(v, _mm256_cmp_ps(k, zero, _CMP_GT_OQ));
        }
      }
      _mm256_maskstore_ps(cr, rows_mask, v);
    };
    __m256 lo[8] = {c00, c10, c20, c30, c40, c50, zero, zero};
    transpose8x8(lo);
    for (int t = 0; t < 8 && t < cols; ++t)
      store_row(t, lo[t]);
    if (cols > 8) {
      __m256 hi[8] = {c01, c11, c21, c31, c41, c51, zero, zero};
      transpose8x8(hi);
      for (int t = 8; t < cols; ++t)
        store_row(t, hi[t - 8]);
    }
  }
}

// Whether to block C^T instead of C. The packed operand is then op(A) (k x m) rather than op(B)
// (k x n), and the other is read in place. Both ways give the same bits (the same FMA chain and k
// blocks per element), so this is purely a speed choice:
// - a short M (fc1 at batch 32: m = 32, n = 512 or 3,136): packing B costs a sizeable share of
//   the compute, packing A almost nothing;
// - a narrow N (an output layer the small path leaves: n = 4 actions): a 16-column panel would
//   be 3/4 padding, while C^T's rows fill it. Measured on Zen 3, C^T was faster at n = 4-5 (NT,
//   TN, TT; NN gained less) but slower at n = 6-15, where the panel is half full or more and
//   C^T's transposing epilogue and 4-row tiles cost more than the padding (BENCHMARKS.md); so
//   n <= 5 only, as on AVX-512 not for a tiny K.
// Both cases have m < 64, which bounds the packed width (worker scratch).
bool block_transposed(const GemmShape& s) {
  if (s.m >= 64) return false;
  return s.n >= 2 * s.m || (s.n <= 5 && s.m >= 2 * s.n && s.k >= 16);
}

// What this path's GEMM differs in from the other paths that read A in place (gemm_blocked.h).
struct Avx2Path {
  static constexpr int kMr = ::rls::kernels::internal::kMr;
  static constexpr int kNr = ::rls::kernels::internal::kNr;
  static constexpr int kKcMax = ::rls::kernels::internal::kKcMax;
  static constexpr int kKcAlign = 8;
  static constexpr int kBBlockEighthsOfL2 = ::rls::kernels::internal::kBBlockEighthsOfL2;
  template <int kRows, bool kRowsContiguous, bool kTransposedOut>
  static constexpr TileKernel kTile =
      f32_gemm_6x16_avx2_fma<kRows, kRowsContiguous, kTransposedOut>;
  static constexpr auto pack_b = f32_pack_b_16_avx2;
  static constexpr auto pack_bt = f32_pack_bt_16_avx2;
  static constexpr auto block_transposed = ::rls::kernels::internal::block_transposed;
};
using Avx2 = GemmReadingAInPlace<Avx2Path>;

}  // namespace

size_t f32_gemm_avx2_worker_scratch_bytes(const GemmShape& shape) {
  return gemm_worker_scratch_bytes<Avx2>(shape);
}

void f32_gemm_avx2_block(const GemmShape& s, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue, float* scratch) {
  gemm_block<Avx2>(s, a, b, c, epilogue, scratch);
}

}  // namespace rls::kernels::internal
