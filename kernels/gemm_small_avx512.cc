// AVX-512 direct GEMM for small products: gemm_small_loops.h instantiated over VecAvx512, with
// register tiles sized for the 32 ZMM registers. Compiled with RLS_AVX512_FLAGS (this file only);
// reached only after cpuid and XGETBV said yes.
#include "kernels/gemm_internal.h"
#include "kernels/gemm_small_loops.h"
#include "kernels/simd_avx512.h"

namespace rls::kernels::internal {
namespace {

struct Avx512SmallTiles {
  // 16 accumulators, each summing 16 k lanes: one reduce_add_each turns the 4x4 tile into one
  // vector of its sums. n = 4 (out.fwd) fills a tile row.
  static constexpr int kDotRows = 4;
  static constexpr int kDotCols = 4;
  // 24 accumulators + the row slice of B in the 32 registers: 4 x 6 vectors for the few rows of
  // a weight gradient (m = actions), 8 x 3 otherwise.
  static constexpr int kWideRows = 4;
  static constexpr int kWideVecs = 6;
  static constexpr int kTallRows = 8;
  static constexpr int kTallVecs = 3;
};

}  // namespace

bool f32_gemm_avx512_small(const GemmShape& shape, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue) {
  return gemm_small_loops<VecAvx512, Avx512SmallTiles>(shape, a, b, c, epilogue);
}

}  // namespace rls::kernels::internal
