// Shared helpers for the kernel tests: a small deterministic RNG, NaN-poisoned buffers, path and
// worker-count switching that restores what was active before.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "kernels/kernel_path.h"
#include "runtime/host/thread_pool.h"

namespace rls::kernels::testing {

// Unit roundoff of float (round to nearest): every float operation returns op(x, y)(1 + d),
// |d| <= kUnitRoundoff.
constexpr double kUnitRoundoff = 1.0 / (1 << 24);

class TestRng {
 public:
  explicit TestRng(uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  uint64_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return state_;
  }
  int uniform_int(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1));
  }
  float uniform(float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>((next() >> 40) * (1.0 / (1ull << 24)));
  }
  template <typename T, size_t N>
  T pick(const T (&items)[N]) {
    return items[next() % N];
  }

 private:
  uint64_t state_;
};

inline float quiet_nan() {
  return std::numeric_limits<float>::quiet_NaN();
}

inline void fill_uniform(TestRng& rng, std::vector<float>& v, float lo = -1.0f, float hi = 1.0f) {
  for (float& x : v)
    x = rng.uniform(lo, hi);
}

// kernels::PathScope with a pool of `workers` threads (none for 1) as the worker pool; the test
// fails if the path cannot be set.
class PathScope {
 public:
  PathScope(KernelPath path, int workers) : scope_(path, start_pool(workers)) {
    EXPECT_TRUE(scope_.status().ok()) << scope_.status().message();
  }

 private:
  ParallelRunner* start_pool(int workers) {
    if (workers <= 1) return nullptr;
    EXPECT_TRUE(pool_.start(workers).ok());
    return &pool_;
  }

  ThreadPool pool_;  // declared first: outlives the scope that names it
  kernels::PathScope scope_;
};

// Every path this CPU and build can run (scalar always): each is compared with the reference.
inline std::vector<KernelPath> paths_under_test() {
  std::vector<KernelPath> paths;
  for (KernelPath path :
       {KernelPath::kScalar, KernelPath::kAvx2Fma, KernelPath::kAvx512, KernelPath::kNeon}) {
    if (kernel_path_supported(path)) paths.push_back(path);
  }
  return paths;
}

inline bool same_bits(const std::vector<float>& x, const std::vector<float>& y) {
  if (x.size() != y.size()) return false;
  for (size_t i = 0; i < x.size(); ++i) {
    uint32_t bx, by;
    static_assert(sizeof(float) == sizeof(uint32_t), "float is 32 bits");
    std::memcpy(&bx, &x[i], sizeof bx);
    std::memcpy(&by, &y[i], sizeof by);
    if (bx != by) return false;
  }
  return true;
}

}  // namespace rls::kernels::testing
