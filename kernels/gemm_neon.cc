// NEON GEMM for aarch64, gemm_blocked.h's Goto/BLIS loops with an 8x12 register tile:
// 24 q-register accumulators, 3 for a row of the packed B panel, 2 for a column of the packed A
// panel, FMAs by lane (vfmaq_laneq_f32) so A needs no broadcasts. Both A and B are packed here
// (A into [kc][8] panels): the by-lane FMA wants the 8 rows of a column of A in two registers,
// which a strided read of A cannot give (gemm_blocked.h's pack-A hook). Edge tiles are computed in
// full on zero-padded panels and go through the same vector epilogue on a staging tile, so every
// element of C sees the same operations wherever the split between workers falls. Only built for
// aarch64 (where NEON is baseline); the dispatcher selects it at compile time.
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

#include "kernels/gemm_blocked.h"
#include "kernels/gemm_internal.h"

namespace rls::kernels::internal {
namespace {

constexpr int kMr = 8;
constexpr int kNr = 12;
// 256 x 12 floats of B = 12 KB and 256 x 8 of A = 8 KB: both micro-panels fit a 32 KB L1.
constexpr int kKcMax = 256;
// 128 rows x 256 deep = 128 KB of packed A and 240 x 256 = 240 KB of packed B: L2 on the
// Cortex-A7x controllers this targets (256 KB - 1 MB).
constexpr int kMcMax = 128;
constexpr int kNcMax = 240;

size_t round_up_64(size_t bytes) {
  return (bytes + 63) & ~size_t{63};
}

size_t packed_b_bytes(int n, int kc) {
  const int nc = n < kNcMax ? n : kNcMax;
  return round_up_64(static_cast<size_t>((nc + kNr - 1) / kNr) * kNr * kc * sizeof(float));
}

size_t packed_a_bytes(int m, int kc) {
  const int mc = m < kMcMax ? m : kMcMax;
  return round_up_64(static_cast<size_t>((mc + kMr - 1) / kMr) * kMr * kc * sizeof(float));
}

// op(B)[0:kc, 0:nc] into panels of [kc][12], zero padded past nc. trans_b: B stored [n][k].
void f32_pack_b_12_neon(const float* b, int ldb, bool trans_b, int kc, int nc, float* out) {
  for (int j0 = 0; j0 < nc; j0 += kNr) {
    const int cols = nc - j0 < kNr ? nc - j0 : kNr;
    float* dst = out + static_cast<ptrdiff_t>(j0) * kc;
    if (!trans_b && cols == kNr) {
      for (int p = 0; p < kc; ++p) {
        const float* row = b + static_cast<ptrdiff_t>(p) * ldb + j0;
        vst1q_f32(dst, vld1q_f32(row));
        vst1q_f32(dst + 4, vld1q_f32(row + 4));
        vst1q_f32(dst + 8, vld1q_f32(row + 8));
        dst += kNr;
      }
      continue;
    }
    for (int p = 0; p < kc; ++p) {
      for (int j = 0; j < kNr; ++j) {
        float v = 0.0f;
        if (j < cols) {
          v = trans_b ? b[static_cast<ptrdiff_t>(j0 + j) * ldb + p]
                      : b[static_cast<ptrdiff_t>(p) * ldb + j0 + j];
        }
        dst[j] = v;
      }
      dst += kNr;
    }
  }
}

// op(A)[0:mc, 0:kc] into panels of [kc][8], zero padded past mc. trans_a: A stored [k][m].
void f32_pack_a_8_neon(const float* a, int lda, bool trans_a, int mc, int kc, float* out) {
  for (int i0 = 0; i0 < mc; i0 += kMr) {
    const int rows = mc - i0 < kMr ? mc - i0 : kMr;
    float* dst = out + static_cast<ptrdiff_t>(i0) * kc;
    if (trans_a && rows == kMr) {
      for (int p = 0; p < kc; ++p) {
        const float* col = a + static_cast<ptrdiff_t>(p) * lda + i0;
        vst1q_f32(dst, vld1q_f32(col));
        vst1q_f32(dst + 4, vld1q_f32(col + 4));
        dst += kMr;
      }
      continue;
    }
    for (int p = 0; p < kc; ++p) {
      for (int r = 0; r < kMr; ++r) {
        float v = 0.0f;
        if (r < rows) {
          v = trans_a ? a[static_cast<ptrdiff_t>(p) * lda + i0 + r]
                      : a[static_cast<ptrdiff_t>(i0 + r) * lda + p];
        }
        dst[r] = v;
      }
      dst += kMr;
    }
  }
}

// One 4-wide piece of a C row through the epilogue, in the reference's order.
inline float32x4_t finish4(float32x4_t acc, const float* c_old, const float* bias,
                           const float* mask, const TileEpilogue& e) {
  const float32x4_t zero = vdupq_n_f32(0.0f);
  float32x4_t v = vmulq_n_f32(acc, e.alpha);
  if (e.load_c) v = vfmaq_n_f32(v, vld1q_f32(c_old), e.beta);
  if (e.last) {
    if (bias != nullptr) v = vaddq_f32(v, vld1q_f32(bias));
    // Select, not vmaxq: FMAX propagates NaN, the reference's v > 0 ? v : 0 gives 0.
    if (e.relu) v = vbslq_f32(vcgtq_f32(v, zero), v, zero);
    if (mask != nullptr) v = vbslq_f32(vcgtq_f32(vld1q_f32(mask), zero), v, zero);
  }
  return v;
}

// The full 8x12 tile on packed panels: c[r][j] for r < 8, j < 12 with row stride ldc. The caller
// stages edge tiles so that this always sees a full tile.
void f32_gemm_8x12_neon(int kc, const float* ap, const float* bp, float* c, ptrdiff_t ldc,
                        const float* bias, const float* mask, ptrdiff_t ldm,
                        const TileEpilogue& e) {
  float32x4_t c00 = vdupq_n_f32(0.0f), c01 = c00, c02 = c00;
  float32x4_t c10 = c00, c11 = c00, c12 = c00;
  float32x4_t c20 = c00, c21 = c00, c22 = c00;
  float32x4_t c30 = c00, c31 = c00, c32 = c00;
  float32x4_t c40 = c00, c41 = c00, c42 = c00;
  float32x4_t c50 = c00, c51 = c00, c52 = c00;
  float32x4_t c60 = c00, c61 = c00, c62 = c00;
  float32x4_t c70 = c00, c71 = c00, c72 = c00;
  for (int p = 0; p < kc; ++p) {
    const float32x4_t b0 = vld1q_f32(bp);
    const float32x4_t b1 = vld1q_f32(bp + 4);
    const float32x4_t b2 = vld1q_f32(bp + 8);
    const float32x4_t a03 = vld1q_f32(ap);
    const float32x4_t a47 = vld1q_f32(ap + 4);
    bp += kNr;
    ap += kMr;
    c00 = vfmaq_laneq_f32(c00, b0, a03, 0);
    c01 = vfmaq_laneq_f32(c01, b1, a03, 0);
    c02 = vfmaq_laneq_f32(c02, b2, a03, 0);
    c10 = vfmaq_laneq_f32(c10, b0, a03, 1);
    c11 = vfmaq_laneq_f32(c11, b1, a03, 1);
    c12 = vfmaq_laneq_f32(c12, b2, a03, 1);
    c20 = vfmaq_laneq_f32(c20, b0, a03, 2);
    c21 = vfmaq_laneq_f32(c21, b1, a03, 2);
    c22 = vfmaq_laneq_f32(c22, b2, a03, 2);
    c30 = vfmaq_laneq_f32(c30, b0, a03, 3);
    c31 = vfmaq_laneq_f32(c31, b1, a03, 3);
    c32 = vfmaq_laneq_f32(c32, b2, a03, 3);
    c40 = vfmaq_laneq_f32(c40, b0, a47, 0);
    c41 = vfmaq_laneq_f32(c41, b1, a47, 0);
    c42 = vfmaq_laneq_f32(c42, b2, a47, 0);
    c50 = vfmaq_laneq_f32(c50, b0, a47, 1);
    c51 = vfmaq_laneq_f32(c51, b1, a47, 1);
    c52 = vfmaq_laneq_f32(c52, b2, a47, 1);
    c60 = vfmaq_laneq_f32(c60, b0, a47, 2);
    c61 = vfmaq_laneq_f32(c61, b1, a47, 2);
    c62 = vfmaq_laneq_f32(c62, b2, a47, 2);
    c70 = vfmaq_laneq_f32(c70, b0, a47, 3);
    c71 = vfmaq_laneq_f32(c71, b1, a47, 3);
    c72 = vfmaq_laneq_f32(c72, b2, a47, 3);
  }
  auto row = [&](int r, float32x4_t v0, float32x4_t v1, float32x4_t v2) {
    float* cr = c + r * ldc;
    const float* mr = mask != nullptr ? mask + r * ldm : nullptr;
    vst1q_f32(cr, finish4(v0, cr, bias, mr, e));
    vst1q_f32(cr + 4, finish4(v1, cr + 4, bias != nullptr ? bias + 4 : nullptr,
                              mr != nullptr ? mr + 4 : nullptr, e));
    vst1q_f32(cr + 8, finish4(v2, cr + 8, bias != nullptr ? bias + 8 : nullptr,
                              mr != nullptr ? mr + 8 : nullptr, e));
  };
  row(0, c00, c01, c02);
  row(1, c10, c11, c12);
  row(2, c20, c21, c22);
  row(3, c30, c31, c32);
  row(4, c40, c41, c42);
  row(5, c50, c51, c52);
  row(6, c60, c61, c62);
  row(7, c70, c71, c72);
}

// An edge tile (rows < 8 or cols < 12): C, bias and mask are copied to a full staging tile, the
// full kernel runs on it, and the valid part is copied back. Zero fill keeps the padding lanes
// finite; their results are discarded.
void f32_gemm_8x12_neon_edge(int kc, const float* ap, const float* bp, float* c, ptrdiff_t ldc,
                             int rows, int cols, const float* bias, const float* mask,
                             ptrdiff_t ldm, const TileEpilogue& e) {
  float tile[kMr * kNr];
  float tile_bias[kNr];
  float tile_mask[kMr * kNr];
  for (int i = 0; i < kMr * kNr; ++i) {
    tile[i] = 0.0f;
    tile_mask[i] = 0.0f;
  }
  for (int j = 0; j < kNr; ++j)
    tile_bias[j] = (bias != nullptr && j < cols) ? bias[j] : 0.0f;
  for (int r = 0; r < rows; ++r) {
    for (int j = 0; j < cols; ++j) {
      if (e.load_c) tile[r * kNr + j] = c[r * ldc + j];
      if (mask != nullptr) tile_mask[r * kNr + j] = mask[r * ldm + j];
    }
  }
  f32_gemm_8x12_neon(kc, ap, bp, tile, kNr, bias != nullptr ? tile_bias : nullptr,
                     mask != nullptr ? tile_mask : nullptr, kNr, e);
  for (int r = 0; r < rows; ++r) {
    for (int j = 0; j < cols; ++j)
      c[r * ldc + j] = tile[r * kNr + j];
  }
}

// gemm_blocked.h's tile for `kRows` rows: the full kernel, or the staged edge tile. Bias and mask
// only on the last k block, where the epilogue reads them.
template <int kRows>
void f32_gemm_tile_neon(int kc, const float* ap, ptrdiff_t, ptrdiff_t, const float* bp, float* c,
                        ptrdiff_t ldc, int cols, const TileEpilogue& e) {
  const float* bias = e.last ? e.bias : nullptr;
  const float* mask = e.last ? e.mask : nullptr;
  if (kRows == kMr && cols == kNr) {
    f32_gemm_8x12_neon(kc, ap, bp, c, ldc, bias, mask, e.ldm, e);
  } else {
    f32_gemm_8x12_neon_edge(kc, ap, bp, c, ldc, kRows, cols, bias, mask, e.ldm, e);
  }
}

// Indexed by rows (1..8); index 0 is never used.
constexpr TileKernel kTiles[kMr + 1] = {
    nullptr,
    f32_gemm_tile_neon<1>,
    f32_gemm_tile_neon<2>,
    f32_gemm_tile_neon<3>,
    f32_gemm_tile_neon<4>,
    f32_gemm_tile_neon<5>,
    f32_gemm_tile_neon<6>,
    f32_gemm_tile_neon<7>,
    f32_gemm_tile_neon<8>,
};

// What gemm_blocked.h's loops need of this path: fixed L2 blocks (the controllers' L2 is not
// read from cpuid), whole 8-row tiles with staged edges, A packed per block after op(B).
struct Neon {
  static constexpr int kMr = ::rls::kernels::internal::kMr;
  static constexpr int kNr = ::rls::kernels::internal::kNr;
  static constexpr int kKcMax = ::rls::kernels::internal::kKcMax;
  static constexpr int kKcAlign = 4;
  static int nc_max() { return kNcMax; }
  static int mc_max(int) { return kMcMax; }
  static int tile_rows(int left) { return left < kMr ? left : kMr; }
  static void pack_b(const float* b, int ldb, int kc, int nc, float* out) {
    f32_pack_b_12_neon(b, ldb, false, kc, nc, out);
  }
  static void pack_bt(const float* b, int ldb, int kc, int nc, float* out) {
    f32_pack_b_12_neon(b, ldb, true, kc, nc, out);
  }
  static constexpr bool kPacksA = true;
  static float* packed_a(float* scratch, const GemmShape& s, int kc_step) {
    return scratch + packed_b_bytes(s.n, kc_step) / sizeof(float);
  }
  static void pack_a(const float* a, int lda, bool trans_a, int mc, int kc, float* out) {
    f32_pack_a_8_neon(a, lda, trans_a, mc, kc, out);
  }
  static const TileKernel* tile_kernels(bool, bool) { return kTiles; }
  static bool block_transposed(const GemmShape&) { return false; }
};

}  // namespace

size_t f32_gemm_neon_worker_scratch_bytes(const GemmShape& shape) {
  // A bound for every k' <= k, not the k block of k: balanced K blocks are not monotonic in k,
  // and a buffer sized for one shape also runs its smaller sub-shapes (a convolution's last
  // chunk).
  const int kc = ((shape.k < kKcMax ? shape.k : kKcMax) + 3) & ~3;
  return packed_b_bytes(shape.n, kc) + packed_a_bytes(shape.m, kc);
}

void f32_gemm_neon_block(const GemmShape& s, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue, float* scratch) {
  gemm_block<Neon>(s, a, b, c, epilogue, scratch);
}

}  // namespace rls::kernels::internal
