#include "runtime/thread_pool.h"

#include <chrono>

namespace rls {
namespace {

// How long a waiting thread spins before it blocks. Waking a blocked thread costs a few
// microseconds on a quiet host, but in a VM whose host has descheduled the idle vCPU it can take
// far longer (200 wakes after 2 ms sleeps on a Zen 5 VM: median 7 us, 90th percentile 474 us,
// worst 4.7 ms), and a gradient step's ~30 runs would wait on it again and again. 1 ms covers the
// gaps inside a step and between the gradient steps of the training loop (four environment steps),
// so workers stay awake while training and sleep only when it pauses. A time budget, not a count of
// PAUSEs: one PAUSE takes from a few to ~140 cycles depending on the CPU (2000 of them were 36 us
// on a Zen 5).
constexpr std::chrono::microseconds kSpinBudget{1000};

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
  const auto deadline = std::chrono::steady_clock::now() + kSpinBudget;
  for (;;) {
    // The clock is read every 64 polls: a vDSO call, cheap but not free.
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      cpu_relax();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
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
  // A new thread allocates as it starts (glibc's pthread_getattr_np under a sanitizer's thread
  // set-up), so start() returns only when every worker runs: what a thread's start allocates
  // belongs to start-up, not to the first runs after it.
  while (started_.load(std::memory_order_acquire) < threads - 1)
    std::this_thread::yield();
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
  started_.fetch_add(1, std::memory_order_release);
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
