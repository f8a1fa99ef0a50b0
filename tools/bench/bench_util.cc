#include "tools/bench/bench_util.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace rls::tools::bench {

double now_ms() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
}

double thread_cpu_ms() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return kMissing;
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

namespace {

double median_of_sorted(const std::vector<double>& v) {
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

Timing summarise(std::vector<double> per_call_ms, std::vector<double> cpu_per_call_ms,
                 int calls_per_sample) {
  Timing t;
  if (per_call_ms.empty()) return t;
  std::sort(per_call_ms.begin(), per_call_ms.end());
  std::sort(cpu_per_call_ms.begin(), cpu_per_call_ms.end());
  const size_t n = per_call_ms.size();
  t.median_ms = median_of_sorted(per_call_ms);
  if (!cpu_per_call_ms.empty()) t.cpu_median_ms = median_of_sorted(cpu_per_call_ms);
  t.min_ms = per_call_ms.front();
  t.max_ms = per_call_ms.back();
  t.samples = static_cast<int>(n);
  t.calls_per_sample = calls_per_sample;
  return t;
}

AlignedBuffer::AlignedBuffer(size_t bytes) : bytes_(bytes) {
  const size_t rounded = (bytes + 63) / 64 * 64;
  data_.reset(std::aligned_alloc(64, rounded == 0 ? 64 : rounded));
  if (data_ != nullptr) std::memset(data_.get(), 0, rounded == 0 ? 64 : rounded);
}

void fill_uniform(float* values, size_t count, Rng& rng) {
  for (size_t i = 0; i < count; ++i)
    values[i] = rng.uniform_float(-1.0f, 1.0f);
}

std::string cpu_model() {
  std::FILE* f = std::fopen("/proc/cpuinfo", "r");
  if (f == nullptr) return "unknown";
  char line[512];
  std::string model = "unknown";
  while (std::fgets(line, sizeof(line), f) != nullptr) {
    if (std::strncmp(line, "model name", 10) == 0) {
      const char* colon = std::strchr(line, ':');
      if (colon != nullptr) {
        model = colon + 1;
        while (!model.empty() && (model.front() == ' ' || model.front() == '\t'))
          model.erase(model.begin());
        while (!model.empty() && (model.back() == '\n' || model.back() == ' '))
          model.pop_back();
      }
      break;
    }
  }
  std::fclose(f);
  return model;
}

double load_average_1m() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f == nullptr) return kMissing;
  double load = kMissing;
  if (std::fscanf(f, "%lf", &load) != 1) load = kMissing;
  std::fclose(f);
  return load;
}

}  // namespace rls::tools::bench
