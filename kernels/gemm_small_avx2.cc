// AVX2+FMA direct GEMM for small products: gemm_small_loops.h instantiated over VecAvx2, with
// register tiles sized for the 16 YMM registers. Compiled with -mavx2 -mfma (this file only);
// reached only after cpuid said yes.
#include "kernels/gemm_internal.h"
#include "kernels/gemm_small_loops.h"
#include "kernels/simd_avx2.h"

namespace rls::kernels::internal {
namespace {

struct Avx2SmallTiles {
  // 8 accumulators + 4 vectors of B + 1 of A: eight independent FMA chains, as many as two FMA
  // pipes of latency 4 need. n = 4 (out.fwd) fills a tile row.
  static constexpr int kDotRows = 2;
  static constexpr int kDotCols = 4;
  // 12 accumulators + a row slice of B + the broadcast of A: 15 and 16 of the 16 registers.
  static constexpr int kWideRows = 4;
  static constexpr int kWideVecs = 3;
  static constexpr int kTallRows = 6;
  static constexpr int kTallVecs = 2;
};

}  // namespace

bool f32_gemm_avx2_small(const GemmShape& shape, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue) {
  return gemm_small_loops<VecAvx2, Avx2SmallTiles>(shape, a, b, c, epilogue);
}

}  // namespace rls::kernels::internal
