#include "tools/bench/fma_peak.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "tools/bench/bench_util.h"

namespace rls::tools::bench {
namespace {

using Loop = uint64_t (*)(int64_t, float*);

Loop available_loop(FmaWidth width) {
#if defined(RLS_BENCH_HAVE_AVX2)
  // libgcc's checks include XGETBV: the OS must save the YMM (and for AVX-512 the ZMM) state.
  __builtin_cpu_init();
  if (width == FmaWidth::kAvx512) {
#if defined(RLS_BENCH_HAVE_AVX512)
    if (__builtin_cpu_supports("avx512f")) return fma_loop_avx512;
#endif
    return nullptr;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return fma_loop_avx2;
  return nullptr;
#elif defined(RLS_BENCH_HAVE_NEON)
  return width == FmaWidth::kVector ? fma_loop_neon : nullptr;
#else
  (void)width;
  return nullptr;
#endif
}

// One measurement: every thread runs `iterations` at once; flops of all threads / wall time
// (and / the calling thread's CPU time, meaningful with one thread).
double measure(Loop loop, int threads, int64_t iterations, double* cpu_gflops) {
  std::vector<float> sinks(static_cast<size_t>(threads) * 16);  // a cache line each
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::vector<std::thread> others;
  for (int t = 1; t < threads; ++t) {
    others.emplace_back([&, t] {
      ready.fetch_add(1);
      while (!go.load()) {
      }
      loop(iterations, &sinks[static_cast<size_t>(t) * 16]);
    });
  }
  while (ready.load() < threads - 1) {
  }
  const double start = now_ms();
  const double cpu_start = thread_cpu_ms();
  go.store(true);
  uint64_t flops = loop(iterations, &sinks[0]);
  const double cpu = thread_cpu_ms() - cpu_start;
  for (std::thread& t : others)
    t.join();
  const double elapsed = now_ms() - start;
  *cpu_gflops = static_cast<double>(flops) / (cpu * 1e6);
  flops *= static_cast<uint64_t>(threads);
  return static_cast<double>(flops) / (elapsed * 1e6);
}

}  // namespace

double fma_peak_gflops(FmaWidth width, int threads, double milliseconds, int trials,
                       double* cpu_gflops) {
  const Loop loop = available_loop(width);
  if (cpu_gflops != nullptr) *cpu_gflops = kMissing;
  if (loop == nullptr) return kMissing;
  // Size the loop from a short calibration run on one thread.
  int64_t iterations = 1 << 16;
  float sink = 0;
  double start = now_ms();
  loop(iterations, &sink);
  double elapsed = now_ms() - start;
  while (elapsed < 1.0) {
    iterations *= 4;
    start = now_ms();
    loop(iterations, &sink);
    elapsed = now_ms() - start;
  }
  iterations = static_cast<int64_t>(static_cast<double>(iterations) * milliseconds / elapsed) + 1;
  // Best, not median: the peak is what the core can do, and any other process only lowers it.
  double best = 0, best_cpu = 0;
  for (int trial = 0; trial < (trials < 1 ? 1 : trials); ++trial) {
    double cpu = 0;
    best = std::max(best, measure(loop, threads, iterations, &cpu));
    best_cpu = std::max(best_cpu, cpu);
  }
  if (cpu_gflops != nullptr && threads == 1) *cpu_gflops = best_cpu;
  return best;
}

}  // namespace rls::tools::bench
