// The machine's floating-point peak as the kernels could reach it: a loop of independent fused
// multiply-adds on the vectors of a kernel path (256-bit AVX2 or 512-bit AVX-512 on x86, NEON on
// aarch64).
#pragma once

#include <cstdint>

namespace rls::tools::bench {

enum class FmaWidth {
  kVector,  // AVX2+FMA (8 lanes) on x86, NEON (4 lanes) on aarch64
  kAvx512,  // AVX-512F (16 lanes), x86 only
};

// GFLOP/s of `threads` threads each running the loop at once (NaN when this CPU, its OS or the
// build lacks that width). Takes about `milliseconds` per measurement, best of `trials`. With one
// thread, *cpu_gflops (if not null) gets the same figure over the thread's CPU time.
double fma_peak_gflops(FmaWidth width, int threads, double milliseconds, int trials,
                       double* cpu_gflops);

// Per-ISA loops: `iterations` rounds of kFmaChains independent FMAs, returns flops performed.
// The result is stored through sink so that the compiler cannot drop the loop.
constexpr int kFmaChains = 12;
uint64_t fma_loop_avx2(int64_t iterations, float* sink);
uint64_t fma_loop_neon(int64_t iterations, float* sink);
constexpr int kFmaChainsAvx512 = 24;
uint64_t fma_loop_avx512(int64_t iterations, float* sink);

}  // namespace rls::tools::bench
