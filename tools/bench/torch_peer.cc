#include "tools/bench/torch_peer.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace rls::bench {
namespace {

// The value after "key": in a one-line JSON object, as a number (NaN if absent or not a number).
double json_number(const std::string& line, const char* key) {
  const std::string quoted = std::string("\"") + key + "\":";
  const size_t at = line.find(quoted);
  if (at == std::string::npos) return kMissing;
  const char* start = line.c_str() + at + quoted.size();
  char* end = nullptr;
  const double value = std::strtod(start, &end);
  return end == start ? kMissing : value;
}

std::string json_string(const std::string& line, const char* key) {
  const std::string quoted = std::string("\"") + key + "\": \"";
  const size_t at = line.find(quoted);
  if (at == std::string::npos) return "";
  const size_t begin = at + quoted.size();
  const size_t end = line.find('"', begin);
  return end == std::string::npos ? "" : line.substr(begin, end - begin);
}

// Single quotes for the shell, with any single quote in the path escaped.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

double children_cpu_ms() {
  rusage usage{};
  if (getrusage(RUSAGE_CHILDREN, &usage) != 0) return kMissing;
  const auto ms = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) * 1e-3;
  };
  return ms(usage.ru_utime) + ms(usage.ru_stime);
}

// Runs one configuration; returns the JSON line ("" on failure, with *error set) and the CPU
// time the child used.
std::string run_once(const TorchOptions& options, int threads, bool shaping, int steps,
                     std::string* error, double* cpu_ms) {
  char args[128];
  std::snprintf(args, sizeof(args), " --threads %d --steps %d --warmup %d%s", threads, steps,
                options.warmup, shaping ? " --shaping" : "");
  const double cpu_start = children_cpu_ms();
  const std::string command = "OPENBLAS_NUM_THREADS=1 " + shell_quote(options.python) + " " +
                              shell_quote(options.anchor) + args + " 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *error = "could not start " + options.python;
    return "";
  }
  std::string json, last;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) {
    last = buffer;
    if (std::strstr(buffer, "\"peer\": \"pytorch\"") != nullptr) json = buffer;
  }
  const int status = pclose(pipe);
  *cpu_ms = children_cpu_ms() - cpu_start;
  if (json.empty() || status != 0) {
    while (!last.empty() && (last.back() == '\n' || last.back() == '\r'))
      last.pop_back();
    *error = last.empty() ? "the peer printed nothing" : last;
    return "";
  }
  return json;
}

}  // namespace

void run_torch_peer(const TorchOptions& options, TorchResults* results) {
  if (options.anchor.empty()) {
    results->skipped = "no --torch-anchor";
    return;
  }
  if (access(options.anchor.c_str(), R_OK) != 0) {
    results->skipped = "anchor not found: " + options.anchor;
    return;
  }
  if (access(options.python.c_str(), X_OK) != 0) {
    results->skipped = "python not found: " + options.python;
    return;
  }
  for (int shaping = 0; shaping < 2; ++shaping) {
    for (int t = 0; t < 2; ++t) {
      std::string error;
      double cpu_ms = 0;
      const std::string line =
          run_once(options, t + 1, shaping == 1, options.steps, &error, &cpu_ms);
      if (line.empty()) {
        // Most often "No module named 'torch'": no point trying the other configurations.
        results->skipped = error;
        return;
      }
      results->ran = true;
      results->version = json_string(line, "torch");
      (shaping == 1 ? results->step_shaping_ms : results->step_ms)[t] =
          json_number(line, "step_ms_median");
      const int short_steps = options.steps / 10 < 2 ? 2 : options.steps / 10;
      if (t == 0 && options.steps > short_steps) {
        double short_cpu_ms = 0;
        if (!run_once(options, 1, shaping == 1, short_steps, &error, &short_cpu_ms).empty()) {
          (shaping == 1 ? results->step_shaping_cpu_ms : results->step_cpu_ms) =
              (cpu_ms - short_cpu_ms) / (options.steps - short_steps);
        }
      }
    }
  }
}

}  // namespace rls::bench
