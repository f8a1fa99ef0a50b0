// Timing and buffers shared by every case of rlshape-bench. The bench is a host tool: it may use
// the heap, but never inside a timed region.
#pragma once

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "runtime/rng.h"

namespace rls::tools::bench {

// A figure that may be missing (OpenBLAS or PyTorch absent, case not selected): NaN prints as
// "n.a." in the table and null in the JSON.
constexpr double kMissing = NAN;
inline bool present(double value) {
  return !std::isnan(value);
}

struct TimingOptions {
  int warmup = 3;    // samples run and thrown away first (caches, page faults, pool wake-up)
  int repeats = 15;  // samples kept; the median is reported
  // A sample repeats a fast call until it lasts at least this long, so that microsecond calls
  // are not measured at the clock's resolution. 0: one call per sample.
  double min_sample_ms = 2.0;
};

struct Timing {
  double median_ms = kMissing;  // per call, wall clock
  // Per call, CPU time of the calling thread: the same as wall time on an idle machine, but
  // blind to the time other processes hold the core. Meaningful for one-thread work only.
  double cpu_median_ms = kMissing;
  double min_ms = kMissing;
  double max_ms = kMissing;
  int samples = 0;
  int calls_per_sample = 0;
};

double now_ms();
double thread_cpu_ms();

// Median, min and max of the per-call times, in milliseconds (and the median CPU time).
Timing summarise(std::vector<double> per_call_ms, std::vector<double> cpu_per_call_ms,
                 int calls_per_sample);

// Times `call` (a callable returning bool: false stops and reports failure via *ok).
template <class Call>
Timing time_median(const TimingOptions& options, Call&& call, bool* ok) {
  *ok = true;
  // Calibrate the calls per sample on the first warm-up call (or a dedicated one).
  int calls = 1;
  double start = now_ms();
  if (!call()) {
    *ok = false;
    return Timing{};
  }
  const double first = now_ms() - start;
  if (options.min_sample_ms > 0 && first < options.min_sample_ms) {
    calls = static_cast<int>(options.min_sample_ms / (first > 1e-4 ? first : 1e-4)) + 1;
    if (calls > 100000) calls = 100000;
  }
  std::vector<double> per_call, cpu_per_call;
  for (int sample = 0; sample < options.warmup + options.repeats; ++sample) {
    start = now_ms();
    const double cpu_start = thread_cpu_ms();
    for (int i = 0; i < calls; ++i) {
      if (!call()) {
        *ok = false;
        return Timing{};
      }
    }
    const double cpu = thread_cpu_ms() - cpu_start;
    const double elapsed = now_ms() - start;
    if (sample >= options.warmup) {
      per_call.push_back(elapsed / calls);
      cpu_per_call.push_back(cpu / calls);
    }
  }
  return summarise(std::move(per_call), std::move(cpu_per_call), calls);
}

// Times two callables side by side, sample by sample (A, B, A, B...), so that a load that comes
// and goes on a shared machine falls on both alike: what a ratio between them needs.
template <class CallA, class CallB>
void time_pair(const TimingOptions& options, CallA&& call_a, CallB&& call_b, Timing* timing_a,
               Timing* timing_b, bool* ok) {
  *ok = true;
  int calls[2] = {1, 1};
  for (int which = 0; which < 2; ++which) {
    const double start = now_ms();
    if (!(which == 0 ? call_a() : call_b())) {
      *ok = false;
      return;
    }
    const double first = now_ms() - start;
    if (options.min_sample_ms > 0 && first < options.min_sample_ms) {
      calls[which] = static_cast<int>(options.min_sample_ms / (first > 1e-4 ? first : 1e-4)) + 1;
      if (calls[which] > 100000) calls[which] = 100000;
    }
  }
  std::vector<double> per_call[2], cpu_per_call[2];
  for (int sample = 0; sample < options.warmup + options.repeats; ++sample) {
    for (int which = 0; which < 2; ++which) {
      const double start = now_ms();
      const double cpu_start = thread_cpu_ms();
      for (int i = 0; i < calls[which]; ++i) {
        if (!(which == 0 ? call_a() : call_b())) {
          *ok = false;
          return;
        }
      }
      const double cpu = thread_cpu_ms() - cpu_start;
      const double elapsed = now_ms() - start;
      if (sample >= options.warmup) {
        per_call[which].push_back(elapsed / calls[which]);
        cpu_per_call[which].push_back(cpu / calls[which]);
      }
    }
  }
  *timing_a = summarise(std::move(per_call[0]), std::move(cpu_per_call[0]), calls[0]);
  *timing_b = summarise(std::move(per_call[1]), std::move(cpu_per_call[1]), calls[1]);
}

// 64-byte-aligned floats or bytes, freed on destruction.
class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(size_t bytes);
  void* data() const { return data_.get(); }
  float* floats() const { return static_cast<float*>(data_.get()); }
  size_t bytes() const { return bytes_; }

 private:
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  std::unique_ptr<void, Free> data_;
  size_t bytes_ = 0;
};

// Uniform floats in [-1, 1): the values do not change the time of a float kernel, but NaNs or
// denormals would, so they are avoided.
void fill_uniform(float* values, size_t count, Rng& rng);

// The machine, as the report prints it.
std::string cpu_model();
double load_average_1m();  // NaN when /proc/loadavg is unreadable

}  // namespace rls::tools::bench
