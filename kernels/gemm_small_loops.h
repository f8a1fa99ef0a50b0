// The direct GEMM for small products, written once over a per-ISA vector type V (simd_avx2.h,
// simd_avx512.h, simd_neon.h) and instantiated by gemm_small_avx2.cc, gemm_small_avx512.cc and
// gemm_small_neon.cc. Products like the
// DQN's output layer at batch 32 (out.fwd 32x4x512 NT, out.dW 4x512x32 TN, out.dX 32x512x4 NN)
// are so few FMAs that the blocked path's packing, its padding of narrow panels and its k
// blocking cost as much as the arithmetic. Here A and B are read in place and C is
// written once, by two kinds of register tile:
// - dot: C = A B^T with both operands contiguous in k (NT). Each element of a kRows x kCols tile
//   has an accumulator summing V::kLanes k lanes; V::reduce_add_each turns kLanes accumulators
//   into one vector of their sums. Taken when m or n is at most 8, where a tile along m or n
//   would be mostly padding, and k is at least a vector.
// - stream: op(B) = B, rows contiguous in n (NN, TN). Each k step loads a row slice of B,
//   broadcasts one element of A per tile row and accumulates. Taken when k is small (B stays in
//   L1) or m is (B is read once).
// The epilogue is the reference's order: alpha * acc + beta * C, + bias, ReLU, ReLU mask.
// Each ISA file chooses the tile shapes (a `Tiles` struct) to fit its register file.
// Internal linkage on purpose, as gemm_blocked.h: this header is compiled with several ISAs' flags.
// Only the files of kernels/ include it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "kernels/gemm.h"

namespace rls::kernels::internal {
namespace {

// Under 2^20 multiply-adds gemm.cc's pool split (kMinFlopsPerWorker = 2^20 flops per worker)
// never gives a second worker, so taking these on the calling thread loses no parallelism and
// makes the result independent of the worker count by construction.
constexpr int64_t kSmallGemmVolume = int64_t{1} << 20;

struct SmallEpilogue {
  float alpha;
  float beta;
  bool load_c;  // beta != 0; otherwise C is not read (it may hold NaN)
  bool relu;
  ptrdiff_t ldm;
};

inline SmallEpilogue small_epilogue(const GemmShape& s, const GemmEpilogue& epilogue) {
  SmallEpilogue e;
  e.alpha = s.alpha;
  e.beta = s.beta;
  e.load_c = s.beta != 0.0f;
  e.relu = epilogue.relu;
  e.ldm = epilogue.ldm;
  return e;
}

// One vector of a C row (lanes [0, n)) through the epilogue. The dot tile's rows only: there is
// one per tile row, so the tests per step cost little beside the tile's k loop.
template <typename V>
inline void small_finish(typename V::Reg v, float* cp, const float* bias_p, const float* mask_p,
                         int n, const SmallEpilogue& e) {
  const bool full = n == V::kLanes;
  // 1 * v is v exactly, and tiny GEMMs are bound by this epilogue's FP and store ops.
  if (e.alpha != 1.0f) v = V::mul(V::set1(e.alpha), v);
  if (e.load_c) v = V::fma(V::set1(e.beta), full ? V::load(cp) : V::load_partial(cp, n), v);
  if (bias_p != nullptr) v = V::add(v, full ? V::load(bias_p) : V::load_partial(bias_p, n));
  if (e.relu) v = V::relu(v);
  if (mask_p != nullptr) {
    v = V::keep_where_positive(full ? V::load(mask_p) : V::load_partial(mask_p, n), v);
  }
  if (full) {
    V::store(cp, v);
  } else {
    V::store_partial(cp, v, n);
  }
}

// C[r][j] = dot(A row r, B row j) for a tile of up to kRows x kCols, k in V::kLanes steps with a
// zero-filled partial tail. A short tile repeats its last row of A or B (the surplus sums are
// never stored): a few wasted FMAs on edge tiles, one instantiation instead of kRows * kCols.
template <typename V, int kRows, int kCols>
void small_dot_tile(int k, const float* a, ptrdiff_t lda, int rows, const float* b, ptrdiff_t ldb,
                    int cols, float* c, ptrdiff_t ldc, const float* bias, const float* mask,
                    const SmallEpilogue& e) {
  using Reg = typename V::Reg;
  constexpr int kLanes = V::kLanes;
  constexpr int kAcc = kRows * kCols;
  static_assert(kAcc % kLanes == 0, "the reduction takes the accumulators kLanes at a time");
  static_assert(kCols <= kLanes, "a tile row's sums must fit one vector");
  const float* ar[kRows];
  const float* br[kCols];
#pragma GCC unroll 32
  for (int t = 0; t < kRows; ++t)
    ar[t] = a + (t < rows ? t : rows - 1) * lda;
#pragma GCC unroll 32
  for (int t = 0; t < kCols; ++t)
    br[t] = b + (t < cols ? t : cols - 1) * ldb;
  Reg acc[kAcc];
#pragma GCC unroll 32
  for (int i = 0; i < kAcc; ++i)
    acc[i] = V::zero();
  auto step = [&](int p, auto load) {
    Reg bv[kCols];
#pragma GCC unroll 32
    for (int j = 0; j < kCols; ++j)
      bv[j] = load(br[j] + p);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r) {
      const Reg av = load(ar[r] + p);
#pragma GCC unroll 32
      for (int j = 0; j < kCols; ++j)
        acc[r * kCols + j] = V::fma(av, bv[j], acc[r * kCols + j]);
    }
  };
  int p = 0;
  for (; p + kLanes <= k; p += kLanes)
    step(p, [](const float* q) { return V::load(q); });
  if (p < k) {
    const int tail = k - p;
    step(p, [tail](const float* q) { return V::load_partial(q, tail); });
  }

  alignas(64) float sums[kAcc];
#pragma GCC unroll 32
  for (int g = 0; g < kAcc; g += kLanes)
    V::store(sums + g, V::reduce_add_each(acc + g));
  for (int r = 0; r < rows; ++r) {
    const float* row = sums + r * kCols;
    small_finish<V>(cols == kLanes ? V::load(row) : V::load_partial(row, cols), c + r * ldc, bias,
                    mask != nullptr ? mask + r * e.ldm : nullptr, cols, e);
  }
}

template <typename V, typename Tiles>
void small_dot(const GemmShape& s, const float* a, const float* b, float* c,
               const GemmEpilogue& epilogue) {
  constexpr int kRows = Tiles::kDotRows;
  constexpr int kCols = Tiles::kDotCols;
  const SmallEpilogue e = small_epilogue(s, epilogue);
  for (int i = 0; i < s.m; i += kRows) {
    const int rows = s.m - i < kRows ? s.m - i : kRows;
    for (int j = 0; j < s.n; j += kCols) {
      const int cols = s.n - j < kCols ? s.n - j : kCols;
      small_dot_tile<V, kRows, kCols>(
          s.k, a + static_cast<ptrdiff_t>(i) * s.lda, s.lda, rows,
          b + static_cast<ptrdiff_t>(j) * s.ldb, s.ldb, cols,
          c + static_cast<ptrdiff_t>(i) * s.ldc + j, s.ldc,
          epilogue.bias != nullptr ? epilogue.bias + j : nullptr,
          epilogue.relu_mask != nullptr ? epilogue.relu_mask + static_cast<ptrdiff_t>(i) * e.ldm + j
                                        : nullptr,
          e);
    }
  }
}

// kRows x kVecs vectors of C from op(A) (A(r, p) = a[r * a_rs + p * a_cs]) and B [k][n] read in
// place. kPartialLast: the last vector has only `tail` lanes, read and written by partial
// operations; a template parameter so that full tiles carry no test in their k loop.
template <typename V, int kRows, int kVecs, bool kPartialLast>
void small_stream_tile(int k, const float* a, ptrdiff_t a_rs, ptrdiff_t a_cs, const float* b,
                       ptrdiff_t ldb, int tail, float* c, ptrdiff_t ldc, const float* bias,
                       const float* mask, const SmallEpilogue& e) {
  using Reg = typename V::Reg;
  constexpr int kLanes = V::kLanes;
  auto load = [tail](const float* q, int v) {
    return kPartialLast && v == kVecs - 1 ? V::load_partial(q, tail) : V::load(q);
  };
  Reg acc[kRows][kVecs];
  // p = 0 multiplies rather than adding to zeroed accumulators: at k = 4 the zeroing would be a
  // sixth of the tile's vector ops. (Only a -0 product's sign can differ from 0 + a b.)
  auto step = [&](int p, bool first) {
    Reg bv[kVecs];
#pragma GCC unroll 32
    for (int v = 0; v < kVecs; ++v)
      bv[v] = load(b + p * ldb + kLanes * v, v);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r) {
      const Reg av = V::set1(a[r * a_rs + p * a_cs]);
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = first ? V::mul(av, bv[v]) : V::fma(av, bv[v], acc[r][v]);
    }
  };
  step(0, true);
  for (int p = 1; p < k; ++p)
    step(p, false);
  // small_finish's steps, each over the whole tile: one test per step and tile rather than per
  // vector, which at k = 4 would cost more than the FMAs. Same operations per element.
  if (e.alpha != 1.0f) {
    const Reg alpha = V::set1(e.alpha);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = V::mul(alpha, acc[r][v]);
  }
  if (e.load_c) {
    const Reg beta = V::set1(e.beta);
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = V::fma(beta, load(c + r * ldc + kLanes * v, v), acc[r][v]);
  }
  if (bias != nullptr) {
#pragma GCC unroll 32
    for (int v = 0; v < kVecs; ++v) {
      const Reg bv = load(bias + kLanes * v, v);
#pragma GCC unroll 32
      for (int r = 0; r < kRows; ++r)
        acc[r][v] = V::add(acc[r][v], bv);
    }
  }
  if (e.relu) {
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = V::relu(acc[r][v]);
  }
  if (mask != nullptr) {
#pragma GCC unroll 32
    for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 32
      for (int v = 0; v < kVecs; ++v)
        acc[r][v] = V::keep_where_positive(load(mask + r * e.ldm + kLanes * v, v), acc[r][v]);
  }
#pragma GCC unroll 32
  for (int r = 0; r < kRows; ++r) {
#pragma GCC unroll 32
    for (int v = 0; v < kVecs; ++v) {
      float* cp = c + r * ldc + kLanes * v;
      if (kPartialLast && v == kVecs - 1) {
        V::store_partial(cp, acc[r][v], tail);
      } else {
        V::store(cp, acc[r][v]);
      }
    }
  }
}

using SmallStreamTile = void (*)(int, const float*, ptrdiff_t, ptrdiff_t, const float*, ptrdiff_t,
                                 int, float*, ptrdiff_t, const float*, const float*,
                                 const SmallEpilogue&);

// Every (rows, vecs) up to kMaxRows x kMaxVecs, indexed by (rows - 1) * kMaxVecs + vecs - 1: a
// tail of rows or vectors takes the instantiation of its own size, so no FMA works on lanes
// beyond the last partial vector.
template <typename V, int kMaxVecs, bool kPartialLast, int... kIdx>
constexpr std::array<SmallStreamTile, sizeof...(kIdx)> make_small_stream_tiles(
    std::integer_sequence<int, kIdx...>) {
  return {{small_stream_tile<V, kIdx / kMaxVecs + 1, kIdx % kMaxVecs + 1, kPartialLast>...}};
}

template <typename V, int kMaxRows, int kMaxVecs>
struct SmallStreamTiles {
  static constexpr int kRows = kMaxRows;
  static constexpr int kVecs = kMaxVecs;
  static constexpr auto kFull = make_small_stream_tiles<V, kMaxVecs, false>(
      std::make_integer_sequence<int, kMaxRows * kMaxVecs>{});
  static constexpr auto kPartial = make_small_stream_tiles<V, kMaxVecs, true>(
      std::make_integer_sequence<int, kMaxRows * kMaxVecs>{});
};

template <typename V, typename Table>
void small_stream_with(const GemmShape& s, const float* a, const float* b, float* c,
                       const GemmEpilogue& epilogue) {
  constexpr int kLanes = V::kLanes;
  constexpr int kWidth = kLanes * Table::kVecs;
  const SmallEpilogue e = small_epilogue(s, epilogue);
  const ptrdiff_t a_rs = s.trans_a ? 1 : s.lda;
  const ptrdiff_t a_cs = s.trans_a ? s.lda : 1;
  // Row tiles outside, so each row of C is written front to back: at n = 512 C (64 KB) does not
  // fit L1 and its lines come from L2 for writing, which the prefetchers hide only for
  // sequential streams. B is re-read per row tile, from L1 or L2: k is small, or there is one
  // row tile.
  for (int i = 0; i < s.m; i += Table::kRows) {
    const int rows = s.m - i < Table::kRows ? s.m - i : Table::kRows;
    for (int j = 0; j < s.n; j += kWidth) {
      const int cols = s.n - j < kWidth ? s.n - j : kWidth;
      const int vecs = (cols + kLanes - 1) / kLanes;
      const int tail = cols - (vecs - 1) * kLanes;
      const int index = (rows - 1) * Table::kVecs + vecs - 1;
      const SmallStreamTile tile = tail == kLanes ? Table::kFull[index] : Table::kPartial[index];
      tile(s.k, a + i * a_rs, a_rs, a_cs, b + j, s.ldb, tail,
           c + static_cast<ptrdiff_t>(i) * s.ldc + j, s.ldc,
           epilogue.bias != nullptr ? epilogue.bias + j : nullptr,
           epilogue.relu_mask != nullptr
               ? epilogue.relu_mask + static_cast<ptrdiff_t>(i) * e.ldm + j
               : nullptr,
           e);
    }
  }
}

// Two stream tile shapes: "wide" for the few rows of a weight gradient (m = actions), "tall"
// otherwise.
template <typename V, typename Tiles>
void small_stream(const GemmShape& s, const float* a, const float* b, float* c,
                  const GemmEpilogue& epilogue) {
  if (s.m <= Tiles::kWideRows) {
    small_stream_with<V, SmallStreamTiles<V, Tiles::kWideRows, Tiles::kWideVecs>>(s, a, b, c,
                                                                                  epilogue);
  } else {
    small_stream_with<V, SmallStreamTiles<V, Tiles::kTallRows, Tiles::kTallVecs>>(s, a, b, c,
                                                                                  epilogue);
  }
}

// The shape rule of every ISA's small path, in units of that ISA's vector: true when it took the
// shape, false to leave it to the blocked path.
template <typename V, typename Tiles>
bool gemm_small_loops(const GemmShape& s, const float* a, const float* b, float* c,
                      const GemmEpilogue& epilogue) {
  if (static_cast<int64_t>(s.m) * s.n * s.k >= kSmallGemmVolume) return false;
  // k of a vector at least: below it the dot tile's lanes would be mostly zero fill.
  if (!s.trans_a && s.trans_b && s.k >= V::kLanes && (s.m <= 8 || s.n <= 8)) {
    small_dot<V, Tiles>(s, a, b, c, epilogue);
    return true;
  }
  // One full vector of columns at least; k <= 32 or m <= 8 bounds how often each row slice of B
  // is re-read from beyond L1.
  if (!s.trans_b && s.n >= V::kLanes && (s.k <= 32 || s.m <= 8)) {
    small_stream<V, Tiles>(s, a, b, c, epilogue);
    return true;
  }
  return false;
}

}  // namespace
}  // namespace rls::kernels::internal
