// The one split formula every dispatcher cuts its range with (kernels/work_share.h), against a
// naive reference: each unit given to the first worker whose exact share boundary lies beyond it;
// and the stealing queue built on it, alone and with threads taking at once.
#include "kernels/work_share.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

namespace rls::kernels {
namespace {

using internal::equal_share;
using internal::Share;
using internal::StealingQueue;

// The owner of each unit by search rather than division: worker w's share ends at
// floor(units * (w + 1) / n), so unit u is the first worker's for which (u + 1) n <= units (w + 1).
std::vector<int> naive_owners(int units, int workers) {
  std::vector<int> owner(static_cast<size_t>(units));
  for (int u = 0; u < units; ++u) {
    int w = 0;
    while (static_cast<int64_t>(units) * (w + 1) < static_cast<int64_t>(u + 1) * workers)
      ++w;
    owner[static_cast<size_t>(u)] = w;
  }
  return owner;
}

TEST(WorkShare, MatchesTheNaiveOwnerOfEveryUnit) {
  for (int workers = 1; workers <= 9; ++workers) {
    for (int units = 0; units <= 130; ++units) {
      const std::vector<int> owner = naive_owners(units, workers);
      int next = 0;
      for (int w = 0; w < workers; ++w) {
        const Share<int> share = equal_share(units, w, workers);
        ASSERT_EQ(share.begin, next) << units << " units, worker " << w << " of " << workers;
        ASSERT_LE(share.begin, share.end);
        const int size = share.end - share.begin;
        EXPECT_TRUE(size == units / workers || size == units / workers + 1)
            << units << " units, worker " << w << " of " << workers;
        for (int u = share.begin; u < share.end; ++u)
          EXPECT_EQ(owner[static_cast<size_t>(u)], w) << units << " units, unit " << u;
        next = share.end;
      }
      EXPECT_EQ(next, units);
    }
  }
}

// Ranges whose product with the worker count overflows 32 bits (the elementwise kernels split
// parameter counts in cache lines as size_t) are cut as exactly.
TEST(WorkShare, LargeRangesStayExact) {
  const size_t units = (size_t{1} << 31) + 12345;
  size_t next = 0;
  for (int w = 0; w < 7; ++w) {
    const Share<size_t> share = equal_share(units, w, 7);
    EXPECT_EQ(share.begin, next);
    // share.end = floor(units (w + 1) / 7), checked by its definition (all below 2^35).
    const uint64_t scaled = uint64_t{units} * static_cast<uint64_t>(w + 1);
    EXPECT_LE(uint64_t{share.end} * 7, scaled);
    EXPECT_GT((uint64_t{share.end} + 1) * 7, scaled);
    next = share.end;
  }
  EXPECT_EQ(next, units);
}

// One worker alone: its own share front to back in runs of at most max_run, then each other
// worker's share from the back, every unit exactly once.
TEST(StealingQueue, ALoneWorkerTakesItsShareThenTheOthersFromTheBack) {
  for (int workers = 1; workers <= 5; ++workers) {
    for (int units = 0; units <= 40; ++units) {
      for (int max_run = 1; max_run <= 4; ++max_run) {
        for (int who = 0; who < workers; ++who) {
          SCOPED_TRACE(::testing::Message() << units << " units, " << workers << " workers, run "
                                            << max_run << ", worker " << who);
          StealingQueue queue(units, workers);
          std::vector<int> taken;
          int begin = 0, end = 0;
          while (queue.take(who, max_run, &begin, &end)) {
            ASSERT_LT(begin, end);
            ASSERT_LE(end - begin, max_run);
            for (int u = begin; u < end; ++u)
              taken.push_back(u);
          }
          // The expected order, built from equal_share: own share ascending in runs, then the
          // others' (who + 1, who + 2, ...) in runs cut from their backs.
          std::vector<int> want;
          const Share<int> own = equal_share(units, who, workers);
          for (int u = own.begin; u < own.end; ++u)
            want.push_back(u);
          for (int i = 1; i < workers; ++i) {
            const Share<int> other = equal_share(units, (who + i) % workers, workers);
            for (int b = other.end; b > other.begin;) {
              const int a = b - max_run > other.begin ? b - max_run : other.begin;
              for (int u = a; u < b; ++u)
                want.push_back(u);
              b = a;
            }
          }
          EXPECT_EQ(taken, want);
        }
      }
    }
  }
}

// Threads taking at once: every unit is taken exactly once, whoever takes it.
TEST(StealingQueue, ConcurrentTakersTakeEveryUnitOnce) {
  constexpr int kUnits = 20000;
  for (int workers = 2; workers <= 4; ++workers) {
    StealingQueue queue(kUnits, workers);
    std::vector<std::atomic<int>> times(kUnits);
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) {
      threads.emplace_back([&queue, &times, w] {
        int begin = 0, end = 0;
        while (queue.take(w, 1 + w, &begin, &end)) {
          for (int u = begin; u < end; ++u)
            times[static_cast<size_t>(u)].fetch_add(1, std::memory_order_relaxed);
        }
      });
    }
    for (std::thread& t : threads)
      t.join();
    for (int u = 0; u < kUnits; ++u)
      ASSERT_EQ(times[static_cast<size_t>(u)].load(), 1) << "unit " << u << ", " << workers;
  }
}

}  // namespace
}  // namespace rls::kernels
