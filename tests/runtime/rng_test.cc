#include "runtime/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace rls {
namespace {

TEST(Rng, MatchesPcg32ReferenceSequence) {
  // pcg32_srandom(42, 54) from the PCG reference implementation's demo output.
  Rng rng(42, 54);
  const uint32_t expected[] = {0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e};
  for (uint32_t value : expected) EXPECT_EQ(rng.next_u32(), value);
}

TEST(Rng, StreamsDiffer) {
  Rng a(7, 1), b(7, 2);
  int same = 0;
  for (int i = 0; i < 1000; ++i) same += a.next_u32() == b.next_u32();
  EXPECT_LT(same, 3);
}

TEST(Rng, SaveRestoreContinuesTheSequence) {
  Rng rng(1, 3);
  for (int i = 0; i < 10; ++i) rng.next_u32();
  Rng::State saved = rng.save();
  const uint32_t next = rng.next_u32();
  Rng other(99, 99);
  other.restore(saved);
  EXPECT_EQ(other.next_u32(), next);
}

TEST(Rng, UniformBelowIsUnbiasedEnough) {
  Rng rng(5, 0);
  int counts[7] = {};
  const int draws = 70000;
  for (int i = 0; i < draws; ++i) {
    const uint32_t v = rng.uniform_below(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  // Chi-squared with 6 degrees of freedom; 22.46 is the 0.999 quantile.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - draws / 7.0) * (c - draws / 7.0) / (draws / 7.0);
  EXPECT_LT(chi2, 22.46);
}

TEST(Rng, UniformFloatInRangeWithPlausibleMean) {
  Rng rng(11, 4);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const float v = rng.uniform_float();
    ASSERT_GE(v, 0.0f);
    ASSERT_LT(v, 1.0f);
    sum += v;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);  // sd of the mean is 0.0009
}

}  // namespace
}  // namespace rls
