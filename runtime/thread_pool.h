// A fixed pool of worker threads made once at startup. run() hands every worker the same task and
// waits; no allocation happens per run, so the training loop may call it freely.
// A training step calls run() ~30 times, microseconds apart: waking a sleeping thread through the
// kernel costs tens of microseconds each time, so workers (and the caller waiting for them) spin
// for a short while on an atomic before they block on the condition variables.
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

 private:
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
  std::atomic<int> pending_{0};
  std::atomic<bool> stopping_{false};
  std::atomic<int> started_{0};  // workers that have entered worker_loop
};

}  // namespace rls
