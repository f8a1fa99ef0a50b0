#include "runtime/host/thread_pool.h"

#include <chrono>

namespace rls {
namespace {

// How long a waiting thread spins before it blocks. Waking a blocked thread is quick on a quiet
// host, but in a VM whose host has descheduled the idle vCPU it can take far longer, up to
// milliseconds (measured on a Zen 5 VM: BENCHMARKS.md), and a gradient step's ~30 runs would wait
// on it again and again. 1 ms covers the gaps inside a step and between the gradient steps of the
// training loop (four environment steps), so workers stay awake while training and sleep only
// when it pauses. A time budget, not a count of PAUSEs: one PAUSE takes from a few to ~140 cycles
// depending on the CPU (the pool's earlier 2000 PAUSEs measured far shorter than those gaps on a
// Zen 5, so its workers fell asleep inside a step).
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

void ThreadPool::publish(ParallelTask task, void* context, int target) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // No worker reads these now: every call that claimed the last run has finished, and a worker
    // reads them only after claiming the run published below.
    task_ = task;
    context_ = context;
    finished_.store(0, std::memory_order_relaxed);
    target_.store(target, std::memory_order_relaxed);
    const uint64_t generation = generation_.load(std::memory_order_relaxed) + 1;
    // Release: a worker that claims this ticket sees task_, context_ and the counters.
    ticket_.store(generation << 32, std::memory_order_release);
    generation_.store(generation, std::memory_order_release);
  }
  wake_.notify_all();
}

void ThreadPool::wait_for(int target) {
  // seq_cst with the workers' increments and their reads of target_: either the last of them sees
  // the target and notifies, or this sees their count and does not wait.
  auto all_done = [this, target] { return finished_.load(std::memory_order_seq_cst) == target; };
  if (spin_until(all_done)) return;
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, all_done);
}

void ThreadPool::run(ParallelTask task, void* context) {
  if (threads_ <= 1) {
    task(context, 0, 1);
    return;
  }
  publish(task, context, threads_ - 1);
  task(context, 0, threads_);
  wait_for(threads_ - 1);
}

void ThreadPool::run_shared(ParallelTask task, void* context) {
  if (threads_ <= 1) {
    task(context, 0, 1);
    return;
  }
  publish(task, context, -1);
  task(context, 0, threads_);
  // The queue is empty now: close the run to workers that have not claimed it yet, and wait only
  // for those that have.
  const uint64_t ticket = ticket_.fetch_or(kClosed, std::memory_order_seq_cst);
  const int claimed = static_cast<int>(ticket & kClaimsMask);
  target_.store(claimed, std::memory_order_seq_cst);
  wait_for(claimed);
}

void ThreadPool::worker_loop(int worker) {
  started_.fetch_add(1, std::memory_order_release);
  uint64_t seen = 0;
  for (;;) {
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
    // Claim this generation's run unless it is closed (run_shared() had no need of this worker)
    // or already superseded (the next wake-up takes the newer one).
    uint64_t ticket = ticket_.load(std::memory_order_acquire);
    bool claimed = false;
    while ((ticket >> 32) == (seen & 0xffffffffu) && (ticket & kClosed) == 0) {
      if (ticket_.compare_exchange_weak(ticket, ticket + 1, std::memory_order_acq_rel)) {
        claimed = true;
        break;
      }
    }
    if (!claimed) continue;
    task_(context_, worker, threads_);
    const int finished = finished_.fetch_add(1, std::memory_order_seq_cst) + 1;
    if (finished == target_.load(std::memory_order_seq_cst)) {
      // Under the mutex, so the notification cannot fall between the waiter's check and its wait.
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace rls
