// How every dispatcher cuts a range of work units over the worker pool, statically (equal_share)
// or with idle workers taking over what a slowed one has not reached (StealingQueue). Statically,
// worker w of n owns
// [units * w / n, units * (w + 1) / n). One formula, so that every kernel's split has the same
// properties: the shares tile the range in worker order with no gap or overlap, and differ by at
// most one unit. The products are taken in 64 bits, so they stay exact for any range a kernel
// splits (also where size_t is 32 bits). Internal to kernels/.
#pragma once

#include <atomic>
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

// Units shared out as equal_share does, each worker taking runs of its own share front to back,
// and, once its share is empty, runs from the back of another worker's share. On a quiet host
// every worker does exactly its equal share, in the order a static split would; on a busy one a
// worker slowed by a neighbour is relieved of what it has not reached, instead of holding up the
// join. What a unit is (rows, images, a group of sums) depends on the shape only, never on who
// takes it, so results stay those of one thread. Relaxed order is enough for the units'
// results: the runner's join publishes them.
class StealingQueue {
 public:
  static constexpr int kMaxWorkers = 64;

  StealingQueue(int units, int workers) : workers_(workers < 1 ? 1 : workers) {
    if (workers_ > kMaxWorkers) workers_ = kMaxWorkers;
    for (int w = 0; w < workers_; ++w) {
      const Share<int> share = equal_share(units, w, workers_);
      shares_[w].store(pack(share.begin, share.end), std::memory_order_relaxed);
    }
  }
  StealingQueue(const StealingQueue&) = delete;
  StealingQueue& operator=(const StealingQueue&) = delete;

  // The next run of at most max_run units for `worker`, as [*begin, *end); false when none is
  // left anywhere.
  bool take(int worker, int max_run, int* begin, int* end) {
    const int own = worker < workers_ ? worker : 0;
    if (take_front(own, max_run, begin, end)) return true;
    for (int i = 1; i < workers_; ++i) {
      if (take_back((own + i) % workers_, max_run, begin, end)) return true;
    }
    return false;
  }

 private:
  static uint64_t pack(int front, int back) {
    return static_cast<uint64_t>(static_cast<uint32_t>(front)) << 32 | static_cast<uint32_t>(back);
  }
  static int front(uint64_t share) { return static_cast<int>(share >> 32); }
  static int back(uint64_t share) { return static_cast<int>(share & 0xffffffffu); }

  bool take_front(int w, int max_run, int* begin, int* end) {
    uint64_t share = shares_[w].load(std::memory_order_relaxed);
    for (;;) {
      const int f = front(share), b = back(share);
      if (f >= b) return false;
      const int n = b - f < max_run ? b - f : max_run;
      if (shares_[w].compare_exchange_weak(share, pack(f + n, b), std::memory_order_relaxed)) {
        *begin = f;
        *end = f + n;
        return true;
      }
    }
  }

  bool take_back(int w, int max_run, int* begin, int* end) {
    uint64_t share = shares_[w].load(std::memory_order_relaxed);
    for (;;) {
      const int f = front(share), b = back(share);
      if (f >= b) return false;
      const int n = b - f < max_run ? b - f : max_run;
      if (shares_[w].compare_exchange_weak(share, pack(f, b - n), std::memory_order_relaxed)) {
        *begin = b - n;
        *end = b;
        return true;
      }
    }
  }

  std::atomic<uint64_t> shares_[kMaxWorkers];
  int workers_;
};

}  // namespace rls::kernels::internal
