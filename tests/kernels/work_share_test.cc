// The one split formula every dispatcher cuts its range with (kernels/work_share.h), against a
// naive reference: each unit given to the first worker whose exact share boundary lies beyond it.
#include "kernels/work_share.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rls::kernels {
namespace {

using internal::equal_share;
using internal::Share;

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

}  // namespace
}  // namespace rls::kernels
