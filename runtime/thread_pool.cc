#include "runtime/thread_pool.h"

namespace rls {
namespace {

// About 50-100 us of PAUSE: longer than the gaps between the GEMMs of a step, far shorter than
// the environment steps between gradient steps.
constexpr int kSpinIterations = 2000;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  __asm__ volatile("yield");
#endif
}

// Spins until done() or the budget runs out; true when done.
template <typename Done>
bool spin_until(Done done) {
  for (int i = 0; i < kSpinIterations; ++i) {
    if (done()) return true;
    cpu_relax();
  }
  return done();
}

}  // namespace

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
    stopping_.store(true, std::memory_order_release);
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
    pending_.store(threads_ - 1, std::memory_order_relaxed);
    // Release: a worker that sees the new generation sees task_ and context_.
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  task(context, 0, threads_);
  auto all_done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
  if (spin_until(all_done)) return;
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, all_done);
}

void ThreadPool::worker_loop(int worker) {
  uint64_t seen = 0;
  for (;;) {
    ParallelTask task;
    void* context;
    auto woken = [&] {
      return stopping_.load(std::memory_order_acquire) ||
             generation_.load(std::memory_order_acquire) != seen;
    };
    if (!spin_until(woken)) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, woken);
    }
    if (stopping_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    // run() does not return (and so never writes these again) before this worker's decrement.
    task = task_;
    context = context_;
    task(context, worker, threads_);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // Under the mutex, so the notification cannot fall between run()'s check and its wait.
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace rls
