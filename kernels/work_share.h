// How every dispatcher cuts a range of work units over the worker pool: worker w of n owns
// [units * w / n, units * (w + 1) / n). One formula, so that every kernel's split has the same
// properties: the shares tile the range in worker order with no gap or overlap, and differ by at
// most one unit. The products are taken in 64 bits, so they stay exact for any range a kernel
// splits (also where size_t is 32 bits). Internal to kernels/.
#pragma once

#include <cstdint>

namespace rls::kernels::internal {

template <typename T>
struct Share {
  T begin;
  T end;
};

// Worker `worker` of `workers` (0 <= worker < workers) over units >= 0 of an int or size_t range.
template <typename T>
constexpr Share<T> equal_share(T units, int worker, int workers) {
  const int64_t n = static_cast<int64_t>(units);
  return {static_cast<T>(n * worker / workers), static_cast<T>(n * (worker + 1) / workers)};
}

}  // namespace rls::kernels::internal
