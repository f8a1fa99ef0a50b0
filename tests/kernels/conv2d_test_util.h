// The conv2d tests' tolerance (see conv2d_test.cc's header): the bound gamma_n for a sum of
// `terms` products, and a check of every element against 2 gamma_n times its magnitude.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernel_test_util.h"

namespace rls::kernels::testing {

inline double conv_gamma_for(int terms) {
  const double n = terms + 2.0 * ((terms + 255) / 256 + 1) + 6.0;
  return n * kUnitRoundoff / (1.0 - n * kUnitRoundoff);
}

inline std::vector<float> absolute(const std::vector<float>& v) {
  std::vector<float> out(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    out[i] = std::fabs(v[i]);
  return out;
}

inline void expect_within(const std::vector<float>& got, const std::vector<float>& want,
                          const std::vector<float>& magnitude, double gamma, const char* what) {
  ASSERT_EQ(got.size(), want.size());
  int reported = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double bound = 2.0 * gamma * magnitude[i] * 1.01 + 1e-37;
    const double err = std::fabs(static_cast<double>(got[i]) - want[i]);
    if (!(err <= bound) && reported++ < 3) {
      ADD_FAILURE() << what << "[" << i << "] = " << got[i] << ", reference " << want[i]
                    << ", error " << err << " > " << bound;
    }
  }
}

}  // namespace rls::kernels::testing
