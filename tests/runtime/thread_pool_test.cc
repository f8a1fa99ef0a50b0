#include "runtime/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "runtime/heap_guard.h"

namespace rls {
namespace {

struct Work {
  std::atomic<int> calls{0};
  // Each worker writes only its own slot, so plain ints; run() returning orders them before the
  // caller's reads.
  int seen[ThreadPool::kMaxThreads] = {};
  // Every worker writes it: atomic, or the workers race with each other. Relaxed is enough, as
  // run() orders the stores before the caller's read.
  std::atomic<int> count_reported{0};
};

void record(void* context, int worker, int worker_count) {
  Work* work = static_cast<Work*>(context);
  work->calls.fetch_add(1);
  work->seen[worker] += 1;
  work->count_reported.store(worker_count, std::memory_order_relaxed);
}

TEST(ThreadPool, EveryWorkerRunsOncePerRun) {
  ThreadPool pool;
  ASSERT_TRUE(pool.start(3).ok());
  for (int round = 0; round < 50; ++round) {
    Work work;
    pool.run(record, &work);
    EXPECT_EQ(work.calls.load(), 3);
    for (int w = 0; w < 3; ++w)
      EXPECT_EQ(work.seen[w], 1);
    EXPECT_EQ(work.count_reported.load(), 3);
  }
}

// Runs back to back (workers still spinning) and runs after a pause long enough for them to
// block again: each run sees every worker exactly once and only its own context, and a run's
// writes are visible to the caller when run() returns.
TEST(ThreadPool, BackToBackAndSpacedRunsEachSeeEveryWorkerOnce) {
  ThreadPool pool;
  ASSERT_TRUE(pool.start(2).ok());
  for (int round = 0; round < 4000; ++round) {
    Work work;
    pool.run(record, &work);
    ASSERT_EQ(work.calls.load(), 2) << round;
    ASSERT_EQ(work.seen[0], 1) << round;
    ASSERT_EQ(work.seen[1], 1) << round;
    if (round % 1000 == 999) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(ThreadPool, RunDoesNotAllocate) {
  ThreadPool pool;
  ASSERT_TRUE(pool.start(2).ok());
  Work warm;
  pool.run(record, &warm);
  const uint64_t before = heap_guard::allocation_count();
  for (int round = 0; round < 20; ++round) {
    Work work;
    pool.run(record, &work);
  }
  EXPECT_EQ(heap_guard::allocation_count(), before);
}

TEST(ThreadPool, RejectsBadCounts) {
  ThreadPool pool;
  EXPECT_EQ(pool.start(0).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(pool.start(ThreadPool::kMaxThreads + 1).code(), StatusCode::kOutOfRange);
  ASSERT_TRUE(pool.start(2).ok());
  EXPECT_EQ(pool.start(2).code(), StatusCode::kFailedPrecondition);
}

TEST(ParallelRun, NullRunnerRunsInline) {
  Work work;
  parallel_run(nullptr, record, &work);
  EXPECT_EQ(work.calls.load(), 1);
  EXPECT_EQ(work.count_reported.load(), 1);
}

}  // namespace
}  // namespace rls
