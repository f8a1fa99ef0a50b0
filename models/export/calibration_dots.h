// The dot products of the int8 calibration's matrix work (models/export/int8_calibration.cc): one
// summation order for every sum, and a lock-step form that keeps it. Separate so that the tests
// can hold the two to the same bits.
#pragma once

#include <algorithm>
#include <cstring>

namespace rls::models::sums {

// Four partial sums over k mod 4, the tail into the first, then (s0 + s1) + (s2 + s3): the
// compiler may not reassociate a double reduction by itself. Every sum below is this one.
inline double dot(const double* a, const double* b, int n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k)
    s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}

// Up to four independent dot products summed in lock-step, each exactly as dot() sums it: one dot
// is a chain of dependent additions, four keep four times as many in flight, and no rounding
// changes (the two-lane vectors hold the partial sums s0, s1 and s2, s3). Jobs past `count` are
// ignored.
struct DotJob {
  const double* a = nullptr;
  const double* b = nullptr;
  int n = 0;
};

typedef double Pair __attribute__((vector_size(16)));

inline Pair load_pair(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void dots(const DotJob* jobs, int count, double* out) {
  Pair low[4] = {}, high[4] = {};
  int common = jobs[0].n / 4;
  for (int d = 1; d < count; ++d)
    common = std::min(common, jobs[d].n / 4);
  if (count == 4) {
    for (int t = 0; t < common; ++t) {
      const int k = 4 * t;
      for (int d = 0; d < 4; ++d) {
        low[d] += load_pair(jobs[d].a + k) * load_pair(jobs[d].b + k);
        high[d] += load_pair(jobs[d].a + k + 2) * load_pair(jobs[d].b + k + 2);
      }
    }
  } else {
    common = 0;
  }
  for (int d = 0; d < count; ++d) {
    const double* a = jobs[d].a;
    const double* b = jobs[d].b;
    int k = 4 * common;
    for (; k + 4 <= jobs[d].n; k += 4) {
      low[d] += load_pair(a + k) * load_pair(b + k);
      high[d] += load_pair(a + k + 2) * load_pair(b + k + 2);
    }
    double s0 = low[d][0];
    for (; k < jobs[d].n; ++k)
      s0 += a[k] * b[k];
    out[d] = (s0 + low[d][1]) + (high[d][0] + high[d][1]);
  }
}

}  // namespace rls::models::sums
