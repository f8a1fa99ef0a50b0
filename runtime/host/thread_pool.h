// A fixed pool of worker threads made once at startup. run() hands every worker the same task and
// waits; run_shared() waits only for the workers that started; no allocation happens per run, so
// the training loop may call either freely.
// A training step calls run() ~30 times, microseconds apart: waking a sleeping thread through the
// kernel can cost more than those gaps each time, so workers (and the caller waiting for them)
// spin for a short while on an atomic before they block on the condition variables.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

#include "runtime/parallel.h"
#include "runtime/status.h"

namespace rls {

class ThreadPool final : public ParallelRunner {
 public:
  static constexpr int kMaxThreads = 64;

  ThreadPool() = default;
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Starts threads - 1 workers (the caller is worker 0). threads in [1, kMaxThreads].
  Status start(int threads);
  int worker_count() const override { return threads_; }
  void run(ParallelTask task, void* context) override;
  void run_shared(ParallelTask task, void* context) override;

 private:
  // Bits of ticket_: the run's generation (its low 32 bits) above, then whether the run is closed
  // to workers that have not claimed it, then how many have.
  static constexpr uint64_t kClosed = uint64_t{1} << 31;
  static constexpr uint64_t kClaimsMask = kClosed - 1;

  void publish(ParallelTask task, void* context, int target);
  void wait_for(int target);
  void worker_loop(int worker);

  int threads_ = 1;
  std::thread workers_[kMaxThreads];
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  ParallelTask task_ = nullptr;
  void* context_ = nullptr;
  // Written under mutex_ (so that blocked waiters see them), read without it while spinning.
  std::atomic<uint64_t> generation_{0};
  // (generation << 32) | kClosed | claims: a worker runs the task only after claiming the current
  // generation's run while it is open.
  std::atomic<uint64_t> ticket_{0};
  // Claimed calls that have returned, and how many run() waits for (-1 until run_shared() knows).
  std::atomic<int> finished_{0};
  std::atomic<int> target_{-1};
  std::atomic<bool> stopping_{false};
  std::atomic<int> started_{0};  // workers that have entered worker_loop
};

}  // namespace rls
