// AVX-512 direct GEMM for products too small to repay the blocked path's setup: the output layer
// of the DQN at batch 32 (out.fwd 32x4x512 NT, out.dW 4x512x32 TN, out.dX 32x512x4 NN) is about
// 1 us of FMAs, so packing a 32-column panel of B (7/8 padding at n = 4), the k blocking and the
// transposing epilogue of the C^T tile cost as much as the arithmetic. Here A and B are read in
// place and C is written once, in two shapes of register tile:
// - dot: C = A B^T with A and B both row-major in k (NT). A 4x4 tile of C holds one accumulator
//   per element, each summing 16 k lanes; a transposing add tree turns the 16 accumulators into
//   one vector of the 16 sums. Used when m or n is at most 8 and k >= 16: all 16 lanes work on k,
//   where any tile along m or n would be mostly padding.
// - stream: op(B) = B, rows of B contiguous in n (NN, TN). Each k step loads a row slice of B,
//   broadcasts one element of A per row of the tile and accumulates, as the blocked tile does but
//   from B itself. Used when k is small (B stays in L1) or m is (B is read once).
// Sums run in a different order from the blocked path (16 k lanes then a tree, or plain k order);
// both are within the bound gemm_test.cc states. Compiled with RLS_AVX512_FLAGS (this file only).
#include <immintrin.h>

#include <array>
#include <cstdint>
#include <utility>

#include "kernels/gemm_avx512_finish.h"
#include "kernels/gemm_blocked.h"
#include "kernels/gemm_internal.h"
#include "kernels/simd_avx512.h"

namespace rls::kernels::internal {
namespace {

// Under 2^20 multiply-adds gemm.cc's pool split (kMinFlopsPerWorker = 2^20 flops per worker)
// never gives a second worker, so taking these on the calling thread loses no parallelism and
// makes the result independent of the worker count by construction.
constexpr int64_t kSmallVolume = int64_t{1} << 20;

TileEpilogue whole_k_epilogue(const GemmShape& s, const GemmEpilogue& epilogue) {
  TileEpilogue e;
  e.alpha = s.alpha;
  e.beta = s.beta;
  e.load_c = s.beta != 0.0f;
  e.last = true;
  e.bias = epilogue.bias;
  e.relu = epilogue.relu;
  e.mask = epilogue.relu_mask;
  e.ldm = epilogue.ldm;
  return e;
}

constexpr int kDotTile = 4;

// C[r][j] = dot(A row r, B row j) for a tile of up to 4 x 4, k in 16-lane steps with a masked
// tail; k >= 16. A short tile repeats its last row of A or B (the surplus sums are never stored):
// a few wasted FMAs on the edge tiles, one instantiation instead of 16.
void f32_gemm_dot_4x4_avx512(int k, const float* a, ptrdiff_t lda, int rows, const float* b,
                             ptrdiff_t ldb, int cols, float* c, ptrdiff_t ldc, const float* bias,
                             const float* mask, const TileEpilogue& e) {
  const float* ar[kDotTile];
  const float* br[kDotTile];
#pragma GCC unroll 32
  for (int t = 0; t < kDotTile; ++t) {
    ar[t] = a + (t < rows ? t : rows - 1) * lda;
    br[t] = b + (t < cols ? t : cols - 1) * ldb;
  }
  __m512 acc[kDotTile][kDotTile];
#pragma GCC unroll 32
  for (int r = 0; r < kDotTile; ++r)
#pragma GCC unroll 32
    for (int j = 0; j < kDotTile; ++j)
      acc[r][j] = _mm512_setzero_ps();
  auto step = [&](int p, __mmask16 m) {
    __m512 bv[kDotTile];
#pragma GCC unroll 32
    for (int j = 0; j < kDotTile; ++j)
      bv[j] = _mm512_maskz_loadu_ps(m, br[j] + p);
#pragma GCC unroll 32
    for (int r = 0; r < kDotTile; ++r) {
      const __m512 av = _mm512_maskz_loadu_ps(m, ar[r] + p);
#pragma GCC unroll 32
      for (int j = 0; j < kDotTile; ++j)
        acc[r][j] = _mm512_fmadd_ps(av, bv[j], acc[r][j]);
    }
  };
  int p = 0;
  for (; p + 16 <= k; p += 16)
    step(p, static_cast<__mmask16>(0xFFFF));
  if (p < k) step(p, lanes(k - p));

  __m512 v[16];
#pragma GCC unroll 32
  for (int r = 0; r < kDotTile; ++r)
#pragma GCC unroll 32
    for (int j = 0; j < kDotTile; ++j)
      v[r * kDotTile + j] = acc[r][j];
  alignas(64) float sums[16];
  _mm512_store_ps(sums, VecAvx512::reduce_add_each(v));
  const __mmask16 m = lanes(cols);
  for (int r = 0; r < rows; ++r) {
    finish_vector(_mm512_maskz_loadu_ps(m, sums + r * kDotTile), c + r * ldc, bias,
                  mask != nullptr ? mask + r * e.ldm : nullptr, m, e);
  }
}

void gemm_dot(const GemmShape& s, const float* a, const float* b, float* c,
              const GemmEpilogue& epilogue) {
  const TileEpilogue e = whole_k_epilogue(s, epilogue);
  for (int i = 0; i < s.m; i += kDotTile) {
    const int rows = s.m - i < kDotTile ? s.m - i : kDotTile;
    for (int j = 0; j < s.n; j += kDotTile) {
      const int cols = s.n - j < kDotTile ? s.n - j : kDotTile;
      const ptrdiff_t mask_at = static_cast<ptrdiff_t>(i) * e.ldm + j;
      f32_gemm_dot_4x4_avx512(s.k, a + static_cast<ptrdiff_t>(i) * s.lda, s.lda, rows,
                              b + static_cast<ptrdiff_t>(j) * s.ldb, s.ldb, cols,
                              c + static_cast<ptrdiff_t>(i) * s.ldc + j, s.ldc,
                              e.bias != nullptr ? e.bias + j : nullptr,
                              e.mask != nullptr ? e.mask + mask_at : nullptr, e);
    }
  }
}

// kRows x kVecs vectors of C from op(A) (A(r, p) = a[r * a_rs + p * a_cs]) and B [k][n] read in
// place; `cols` <= 16 kVecs columns exist, the rest of the last vector is masked.
template <int kRows, int kVecs>
void f32_gemm_stream_avx512(int k, const float* a, ptrdiff_t a_rs, ptrdiff_t a_cs, const float* b,
                            ptrdiff_t ldb, int cols, float* c, ptrdiff_t ldc, const float* bias,
                            const float* mask, const TileEpilogue& e) {
  __m512 acc[kRows][kVecs];
  __mmask16 m[kVecs];
#pragma GCC unroll 32
  for (int v = 0; v < kVecs; ++v) {
    const int left = cols - 16 * v;
    m[v] = lanes(left < 16 ? left : 16);
  }
  // p = 0 multiplies rather than adding to zeroed accumulators: at k = 4 the zeroing would be a
  // sixth of the tile's vector ops. (Only a -0 product's sign can differ from 0 + a b.)
  auto step = [&](int p, bool first) {
    __m512 bv[kVecs];
#pragma GCC unroll 32
    for (int v = 0; v < kVecs; ++v)
      bv[v] = _mm512_maskz_loadu_ps(m[v], b + p * ldb + 16 * v);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r) {
      const __m512 av = _mm512_set1_ps(a[r * a_rs + p * a_cs]);
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = first ? _mm512_mul_ps(av, bv[v]) : _mm512_fmadd_ps(av, bv[v], acc[r][v]);
    }
  };
  step(0, true);
  for (int p = 1; p < k; ++p)
    step(p, false);
  // finish_vector's steps, each over the whole tile: one test per step and tile rather than per
  // vector, which at k = 4 would cost more than the FMAs. Same operations per element.
  const __m512 zero = _mm512_setzero_ps();
  if (e.alpha != 1.0f) {
    const __m512 alpha = _mm512_set1_ps(e.alpha);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = _mm512_mul_ps(alpha, acc[r][v]);
  }
  if (e.load_c) {
    const __m512 beta = _mm512_set1_ps(e.beta);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] =
            _mm512_fmadd_ps(beta, _mm512_maskz_loadu_ps(m[v], c + r * ldc + 16 * v), acc[r][v]);
  }
  if (bias != nullptr) {
#pragma GCC unroll 32
    for (int v = 0; v < kVecs; ++v) {
      const __m512 bv = _mm512_maskz_loadu_ps(m[v], bias + 16 * v);
#pragma GCC unroll 32
      for (int r = 0; r < kRows; ++r)
        acc[r][v] = _mm512_add_ps(acc[r][v], bv);
    }
  }
  if (e.relu) {
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = _mm512_max_ps(acc[r][v], zero);
  }
  if (mask != nullptr) {
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v) {
        const __m512 mv = _mm512_maskz_loadu_ps(m[v], mask + r * e.ldm + 16 * v);
        acc[r][v] = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(mv, zero, _CMP_GT_OQ), acc[r][v]);
      }
  }
#pragma GCC unroll 32
  for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
    for (int v = 0; v < kVecs; ++v)
      _mm512_mask_storeu_ps(c + r * ldc + 16 * v, m[v], acc[r][v]);
}

using StreamTile = void (*)(int, const float*, ptrdiff_t, ptrdiff_t, const float*, ptrdiff_t, int,
                            float*, ptrdiff_t, const float*, const float*, const TileEpilogue&);

// Two tile shapes: up to 4 rows x 6 vectors for the few rows of a weight gradient (m = actions),
// up to 8 rows x 3 vectors otherwise. Both keep 24 accumulators plus the B row slice in the 32 ZMM
// registers; a tail of rows or of vectors takes the instantiation of its own size, so no FMA works
// on lanes that do not exist beyond the last partial vector.
constexpr int kWideRows = 4;
constexpr int kWideVecs = 6;
constexpr int kTallRows = 8;
constexpr int kTallVecs = 3;

template <int kMaxVecs, int... kIdx>
constexpr auto make_stream_tiles(std::integer_sequence<int, kIdx...>) {
  return std::array<StreamTile, sizeof...(kIdx)>{
      f32_gemm_stream_avx512<kIdx / kMaxVecs + 1, kIdx % kMaxVecs + 1>...};
}
// Indexed by (rows - 1) * max_vecs + (vecs - 1).
constexpr auto kWideTiles =
    make_stream_tiles<kWideVecs>(std::make_integer_sequence<int, kWideRows * kWideVecs>{});
constexpr auto kTallTiles =
    make_stream_tiles<kTallVecs>(std::make_integer_sequence<int, kTallRows * kTallVecs>{});

void gemm_stream(const GemmShape& s, const float* a, const float* b, float* c,
                 const GemmEpilogue& epilogue) {
  const TileEpilogue e = whole_k_epilogue(s, epilogue);
  const bool wide = s.m <= kWideRows;
  const int max_rows = wide ? kWideRows : kTallRows;
  const int max_vecs = wide ? kWideVecs : kTallVecs;
  const StreamTile* tiles = wide ? kWideTiles.data() : kTallTiles.data();
  const ptrdiff_t a_rs = s.trans_a ? 1 : s.lda;
  const ptrdiff_t a_cs = s.trans_a ? s.lda : 1;
  // Row tiles outside, so each row of C is written front to back: at n = 512 C (64 KB) does not
  // fit L1 and its lines come from L2 for writing, which the prefetchers hide only for sequential
  // streams (column strips outside took 1.8x as long at 32x512x4). B is re-read per row tile,
  // from L1 or L2: k is small, or there is one row tile.
  for (int i = 0; i < s.m; i += max_rows) {
    const int rows = s.m - i < max_rows ? s.m - i : max_rows;
    for (int j = 0; j < s.n; j += 16 * max_vecs) {
      const int cols = s.n - j < 16 * max_vecs ? s.n - j : 16 * max_vecs;
      const int vecs = (cols + 15) / 16;
      tiles[(rows - 1) * max_vecs + vecs - 1](
          s.k, a + i * a_rs, a_rs, a_cs, b + j, s.ldb, cols,
          c + static_cast<ptrdiff_t>(i) * s.ldc + j, s.ldc,
          e.bias != nullptr ? e.bias + j : nullptr,
          e.mask != nullptr ? e.mask + static_cast<ptrdiff_t>(i) * e.ldm + j : nullptr, e);
    }
  }
}

}  // namespace

bool f32_gemm_avx512_small(const GemmShape& s, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue) {
  if (static_cast<int64_t>(s.m) * s.n * s.k >= kSmallVolume) return false;
  // k >= 16: below one vector of k the dot tile's lanes would be mostly masked.
  if (!s.trans_a && s.trans_b && s.k >= 16 && (s.m <= 8 || s.n <= 8)) {
    gemm_dot(s, a, b, c, epilogue);
    return true;
  }
  // n >= 16: one full vector of columns at least; k <= 32 or m <= 8 bounds how often each row
  // slice of B is re-read from beyond L1.
  if (!s.trans_b && s.n >= 16 && (s.k <= 32 || s.m <= 8)) {
    gemm_stream(s, a, b, c, epilogue);
    return true;
  }
  return false;
}

}  // namespace rls::kernels::internal
