// A fixed pool of worker threads made once at startup. run() hands every worker the same task and
// waits; no allocation happens per run, so the training loop may call it freely.
#pragma once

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
  uint64_t generation_ = 0;
  int pending_ = 0;
  bool stopping_ = false;
};

}  // namespace rls
