// The Goto/BLIS loops every blocked GEMM path shares (gemm_avx2.cc, gemm_avx512.cc, gemm_neon.cc):
// C in NC-column by KC-deep blocks, each block of op(B) packed into micro-panels that a register
// tile walks down the rows of A with, and the choice of blocking C or C^T. Each path supplies its
// tile, packers, block sizes and that choice as an `Isa` struct from its own anonymous namespace,
// so every instantiation is private to the file compiled with that ISA's flags (no shared symbol
// that the linker could resolve to another ISA's code); a path that reads A in place gives only
// what differs and takes the rest from GemmReadingAInPlace below:
//   kMr, kNr, kKcMax, kKcAlign     the register tile and the k blocking
//   nc_max(), mc_max(kc)           columns of a B block, rows of A per block at depth kc
//   tile_rows(left)                rows of the next tile when `left` rows of the block remain
//   pack_b, pack_bt                op(B) = B or B^T into [kc][kNr] micro-panels
//   kPacksA                        whether A is packed too (a by-lane FMA wants a column of A in
//                                  registers, which a strided read cannot give); then
//   packed_a(scratch, s, kc), pack_a  where the packed block of A lies and how it is packed
//   tile_kernels(trans_a, transposed_out), block_transposed(s)
// Only the files of kernels/ include it.
#pragma once

#include <cstddef>
#include <utility>

#include "kernels/gemm.h"
#include "kernels/kernel_path.h"

namespace rls::kernels::internal {

// What a register tile needs to finish its block of C.
struct TileEpilogue {
  float alpha;
  float beta;   // 1 after the first k block
  bool load_c;  // false only on the first k block with beta == 0: C may hold NaN
  bool last;    // last k block: bias, ReLU and mask now
  const float* bias;
  bool relu;
  const float* mask;
  ptrdiff_t ldm;
};

// A tile of `rows` (1..Isa::kMr) x up to Isa::kNr: (kc, a, a_rs, a_cs, packed panel, c, ldc,
// cols, epilogue). A(r, p) = a[r * a_rs + p * a_cs]; where the path packs A, a is the tile's
// packed [kc][kMr] panel and the strides are not used.
using TileKernel = void (*)(int, const float*, ptrdiff_t, ptrdiff_t, const float*, float*,
                            ptrdiff_t, int, const TileEpilogue&);

// Helpers with internal linkage on purpose: this header is compiled with several ISAs' flags.
namespace {

// Equal k blocks no deeper than kc_max, rounded to `align` (the packers' transposes). A function
// of k alone: every element of C is summed over the same blocks whatever the split of C and
// whichever way (C or C^T) a block is run.
inline int gemm_k_block(int k, int kc_max, int align) {
  const int blocks = (k + kc_max - 1) / kc_max;
  const int kc = (k + blocks - 1) / blocks;
  return (kc + align - 1) / align * align;
}

// The blocks that share L2 (the packed op(B) block, kc x nc, and the rows of A re-read beside
// it) as fractions of the CPU's L2, so that a 512 KB L2 (Zen 3) gets blocks that fit it and a
// 1 MB one (Zen 5, where the fractions were tuned) the measured ones. Neither changes a result:
// each element of C is still summed over the same k blocks in the same order (kc, which does
// decide the order, stays a constant of the path). Unknown L2: 1 MB.
inline size_t gemm_l2_bytes() {
  const size_t l2 = cpu_l2_cache_bytes();
  return l2 >= 128 * 1024 ? l2 : 1024 * 1024;
}

// Columns of a packed op(B) block of `fraction_eighths`/8 of L2 at depth kc, a multiple of nr
// and at least one panel.
inline int gemm_nc_from_l2(int kc, int nr, int fraction_eighths) {
  const size_t bytes = gemm_l2_bytes() / 8 * static_cast<size_t>(fraction_eighths);
  int nc = static_cast<int>(bytes / (static_cast<size_t>(kc) * sizeof(float))) / nr * nr;
  return nc < nr ? nr : nc;
}

// Rows of A at depth kc that fill `bytes`.
inline int gemm_rows_in(size_t bytes, int kc) {
  return static_cast<int>(bytes / (static_cast<size_t>(kc) * sizeof(float)));
}

// Rows of the next tile: kMr, except that a remainder of kMr + 1 .. 1.5 kMr rows is split into
// two near-equal tiles so that no tile is too short to hide the FMA latency.
template <int kMr>
int gemm_tile_rows(int left) {
  if (left <= kMr) return left;
  if (left <= kMr + kMr / 2) return (left + 1) / 2;
  return kMr;
}

}  // namespace

// The blocked loops on C (transposed_out false) or on C^T = op(B)^T op(A)^T with s, a, b already
// swapped by the caller (transposed_out true: tile (i, j) of the swapped problem is C(j, i)).
template <typename Isa>
void gemm_blocked(const GemmShape& s, const float* a, const float* b, float* c,
                  const GemmEpilogue& epilogue, float* scratch, bool transposed_out) {
  constexpr int kMr = Isa::kMr;
  constexpr int kNr = Isa::kNr;
  const int kc_step = gemm_k_block(s.k, Isa::kKcMax, Isa::kKcAlign);
  const ptrdiff_t a_rs = s.trans_a ? 1 : s.lda;
  const ptrdiff_t a_cs = s.trans_a ? s.lda : 1;
  const TileKernel* kernels = Isa::tile_kernels(s.trans_a, transposed_out);
  const ptrdiff_t ldc = s.ldc;
  const ptrdiff_t ldm = epilogue.ldm;
  // Rows of A per block: re-read once per micro-panel of B, so it should live in L2 beside B.
  int mc_step = Isa::mc_max(kc_step);
  mc_step = mc_step < kMr ? kMr : mc_step / kMr * kMr;

  const int nc_max = Isa::nc_max();
  for (int jc = 0; jc < s.n; jc += nc_max) {
    const int nc = s.n - jc < nc_max ? s.n - jc : nc_max;
    for (int pc = 0; pc < s.k; pc += kc_step) {
      const int kc = s.k - pc < kc_step ? s.k - pc : kc_step;
      if (s.trans_b) {
        Isa::pack_bt(b + static_cast<ptrdiff_t>(jc) * s.ldb + pc, s.ldb, kc, nc, scratch);
      } else {
        Isa::pack_b(b + static_cast<ptrdiff_t>(pc) * s.ldb + jc, s.ldb, kc, nc, scratch);
      }
      TileEpilogue e;
      e.alpha = s.alpha;
      e.beta = pc == 0 ? s.beta : 1.0f;
      e.load_c = pc != 0 || s.beta != 0.0f;
      e.last = pc + kc == s.k;
      e.relu = epilogue.relu;
      e.ldm = ldm;
      for (int ic = 0; ic < s.m; ic += mc_step) {
        const int mc = s.m - ic < mc_step ? s.m - ic : mc_step;
        float* packed_a = nullptr;
        if constexpr (Isa::kPacksA) {
          packed_a = Isa::packed_a(scratch, s, kc_step);
          Isa::pack_a(a + ic * a_rs + pc * a_cs, s.lda, s.trans_a, mc, kc, packed_a);
        }
        for (int jr = 0; jr < nc; jr += kNr) {
          const int cols = nc - jr < kNr ? nc - jr : kNr;
          const int col = jc + jr;
          const float* bp = scratch + static_cast<ptrdiff_t>(jr) * kc;
          if (!transposed_out) e.bias = epilogue.bias != nullptr ? epilogue.bias + col : nullptr;
          // Down the rows of A with one micro-panel of B, which stays in L1.
          for (int ir = 0; ir < mc;) {
            const int rows = Isa::tile_rows(mc - ir);
            const int row = ic + ir;
            // (row, col) is a position in the problem being blocked; in C it is (col, row) when
            // the problem is C^T.
            const ptrdiff_t c_row = transposed_out ? col : row;
            const ptrdiff_t c_col = transposed_out ? row : col;
            if (transposed_out) e.bias = epilogue.bias != nullptr ? epilogue.bias + row : nullptr;
            e.mask =
                epilogue.relu_mask != nullptr ? epilogue.relu_mask + c_row * ldm + c_col : nullptr;
            const float* ap = Isa::kPacksA ? packed_a + static_cast<ptrdiff_t>(ir) * kc
                                           : a + row * a_rs + pc * a_cs;
            kernels[rows](kc, ap, a_rs, a_cs, bp, c + c_row * ldc + c_col, ldc, cols, e);
            ir += rows;
          }
        }
      }
    }
  }
}

// The tile kernels of 1..kMr rows (entry 0 unused) for one layout of A and of the output.
template <typename Path, bool kRowsContiguous, bool kTransposedOut, int... kRows>
const TileKernel* gemm_tiles_by_rows(std::integer_sequence<int, kRows...>) {
  static constexpr TileKernel kTiles[] = {
      nullptr, Path::template kTile<kRows + 1, kRowsContiguous, kTransposedOut>...};
  return kTiles;
}

// The `Isa` of a path whose register tile reads A in place (AVX2, AVX-512), from what differs
// between such paths: Path gives kMr, kNr, kKcMax, kKcAlign, kBBlockEighthsOfL2 (the packed B
// block's share of L2), the tile kTile<rows, rows_contiguous, transposed_out>, pack_b, pack_bt and
// block_transposed. The rows of A per block take a quarter of L2 beside the packed B block.
template <typename Path>
struct GemmReadingAInPlace : Path {
  static int nc_max() { return gemm_nc_from_l2(Path::kKcMax, Path::kNr, Path::kBBlockEighthsOfL2); }
  static int mc_max(int kc) { return gemm_rows_in(gemm_l2_bytes() / 4, kc); }
  static int tile_rows(int left) { return gemm_tile_rows<Path::kMr>(left); }
  static constexpr bool kPacksA = false;
  static const TileKernel* tile_kernels(bool rows_contiguous, bool transposed_out) {
    constexpr std::make_integer_sequence<int, Path::kMr> rows{};
    if (transposed_out) {
      return rows_contiguous ? gemm_tiles_by_rows<Path, true, true>(rows)
                             : gemm_tiles_by_rows<Path, false, true>(rows);
    }
    return rows_contiguous ? gemm_tiles_by_rows<Path, true, false>(rows)
                           : gemm_tiles_by_rows<Path, false, false>(rows);
  }
};

// One worker's block: C, or C^T when Isa::block_transposed(s) says so.
template <typename Isa>
void gemm_block(const GemmShape& s, const float* a, const float* b, float* c,
                const GemmEpilogue& epilogue, float* scratch) {
  if (!Isa::block_transposed(s)) {
    gemm_blocked<Isa>(s, a, b, c, epilogue, scratch, false);
    return;
  }
  // C^T = op(B)^T op(A)^T: op(B)^T is B read with the opposite transpose flag, likewise A.
  GemmShape t = s;
  t.m = s.n;
  t.n = s.m;
  t.trans_a = !s.trans_b;
  t.trans_b = !s.trans_a;
  t.lda = s.ldb;
  t.ldb = s.lda;
  gemm_blocked<Isa>(t, b, a, c, epilogue, scratch, true);
}

// Scratch of one worker of a path that reads A in place: op(B) packed (n columns), or op(A) when a
// block is run as C^T, which
// block_transposed() allows only for fewer than 64 rows; sub-blocks are never larger than the
// shape. Not the k block itself: balancing the k blocks makes it non-monotonic (k = 1264 takes
// 320 while k = 1536 takes 312 on AVX2), and callers size one buffer for a shape and run its
// smaller sub-shapes (a convolution's last chunk) in it. This bound holds for every k' <= k.
template <typename Isa>
size_t gemm_worker_scratch_bytes(const GemmShape& shape) {
  const int short_m = shape.m < 63 ? shape.m : 63;
  const int packed = shape.n > short_m ? shape.n : short_m;
  const int nc = packed < Isa::nc_max() ? packed : Isa::nc_max();
  const size_t panels = static_cast<size_t>((nc + Isa::kNr - 1) / Isa::kNr);
  const int kc = shape.k < Isa::kKcMax ? shape.k : Isa::kKcMax;
  const int kc_bound = (kc + Isa::kKcAlign - 1) / Isa::kKcAlign * Isa::kKcAlign;
  const size_t bytes = panels * Isa::kNr * static_cast<size_t>(kc_bound) * sizeof(float);
  return (bytes + 63) & ~size_t{63};
}

}  // namespace rls::kernels::internal
