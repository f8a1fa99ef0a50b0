// NEON direct GEMM for small products: gemm_small_loops.h instantiated over VecNeon, with
// register tiles sized for the 32 q registers. Only built for aarch64 (NEON is baseline there).
#include "kernels/gemm_internal.h"
#include "kernels/gemm_small_loops.h"
#include "kernels/simd_neon.h"

namespace rls::kernels::internal {
namespace {

struct NeonSmallTiles {
  // 16 accumulators + 4 vectors of B + 1 of A; each tile row's 4 sums are one reduction.
  static constexpr int kDotRows = 4;
  static constexpr int kDotCols = 4;
  // Accumulators + a row slice of B + one register per row for A (NEON has no broadcast memory
  // operand): 20 + 5 + 4 and 18 + 3 + 6 of the 32. AVX-512's 4x6 and 8x3 spilled in the k loop.
  static constexpr int kWideRows = 4;
  static constexpr int kWideVecs = 5;
  static constexpr int kTallRows = 6;
  static constexpr int kTallVecs = 3;
};

}  // namespace

bool f32_gemm_neon_small(const GemmShape& shape, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue) {
  return gemm_small_loops<VecNeon, NeonSmallTiles>(shape, a, b, c, epilogue);
}

}  // namespace rls::kernels::internal
