#include "runtime/host/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "runtime/host/heap_guard.h"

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

// A task that shares its units through a counter, as the kernels' stealing queues do, and notes
// which workers it ran on and whether any call is still running.
struct SharedWork {
  int units = 0;
  std::atomic<int> next{0};
  std::atomic<int> done_units{0};
  std::atomic<int> running{0};
  int seen[ThreadPool::kMaxThreads] = {};
};

void take_units(void* context, int worker, int) {
  SharedWork* work = static_cast<SharedWork*>(context);
  work->running.fetch_add(1);
  work->seen[worker] += 1;
  for (int u = work->next.fetch_add(1); u < work->units; u = work->next.fetch_add(1)) {
    // A little work per unit, so that the workers overlap.
    volatile int sink = 0;
    for (int i = 0; i < 200; ++i)
      sink = sink + i;
    work->done_units.fetch_add(1);
  }
  work->running.fetch_sub(1);
}

// run_shared(): worker 0 is called exactly once, every other worker at most once, every unit is
// done, and no call is still running when it returns; runs back to back and after pauses long
// enough for the workers to block. A plain run() after each still sees every worker exactly once,
// so a worker that run_shared() skipped is neither lost nor counted twice.
TEST(ThreadPool, RunSharedWaitsForEveryCallItMadeAndRunStillSeesEveryWorker) {
  for (int threads = 2; threads <= 3; ++threads) {
    ThreadPool pool;
    ASSERT_TRUE(pool.start(threads).ok());
    for (int round = 0; round < 3000; ++round) {
      SharedWork shared;
      shared.units = round % 7 == 0 ? 0 : 40;
      pool.run_shared(take_units, &shared);
      ASSERT_EQ(shared.running.load(), 0) << round;
      ASSERT_EQ(shared.done_units.load(), shared.units) << round;
      ASSERT_EQ(shared.seen[0], 1) << round;
      for (int w = 1; w < threads; ++w)
        ASSERT_LE(shared.seen[w], 1) << round << " worker " << w;
      Work work;
      pool.run(record, &work);
      ASSERT_EQ(work.calls.load(), threads) << round;
      for (int w = 0; w < threads; ++w)
        ASSERT_EQ(work.seen[w], 1) << round << " worker " << w;
      if (round % 1000 == 999) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
}

TEST(ThreadPool, RunSharedDoesNotAllocate) {
  ThreadPool pool;
  ASSERT_TRUE(pool.start(2).ok());
  SharedWork warm;
  pool.run_shared(take_units, &warm);
  const uint64_t before = heap_guard::allocation_count();
  for (int round = 0; round < 20; ++round) {
    SharedWork work;
    work.units = 10;
    pool.run_shared(take_units, &work);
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
  SharedWork shared;
  shared.units = 5;
  parallel_run_shared(nullptr, take_units, &shared);
  EXPECT_EQ(shared.seen[0], 1);
  EXPECT_EQ(shared.done_units.load(), 5);
}

}  // namespace
}  // namespace rls
