#include "runtime/thread_pool.h"

namespace rls {

Status ThreadPool::start(int threads) {
  if (threads_ > 1) {
    return Status::Error(StatusCode::kFailedPrecondition, "thread pool: already started");
  }
  if (threads < 1 || threads > kMaxThreads) {
    return Status::Error(StatusCode::kOutOfRange, "thread pool: %d threads, allowed 1..%d", threads,
                         kMaxThreads);
  }
  threads_ = threads;
  for (int w = 1; w < threads; ++w)
    workers_[w] = std::thread(&ThreadPool::worker_loop, this, w);
  return Status::Ok();
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (int w = 1; w < threads_; ++w) {
    if (workers_[w].joinable()) workers_[w].join();
  }
}

void ThreadPool::run(ParallelTask task, void* context) {
  if (threads_ <= 1) {
    task(context, 0, 1);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = task;
    context_ = context;
    pending_ = threads_ - 1;
    ++generation_;
  }
  wake_.notify_all();
  task(context, 0, threads_);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
}

void ThreadPool::worker_loop(int worker) {
  uint64_t seen = 0;
  for (;;) {
    ParallelTask task;
    void* context;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      task = task_;
      context = context_;
    }
    task(context, worker, threads_);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

}  // namespace rls
