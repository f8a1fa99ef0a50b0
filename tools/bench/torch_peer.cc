#include "tools/bench/torch_peer.h"

#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

extern char** environ;

namespace rls::tools::bench {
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

double children_cpu_ms() {
  rusage usage{};
  if (getrusage(RUSAGE_CHILDREN, &usage) != 0) return kMissing;
  const auto ms = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) * 1e-3;
  };
  return ms(usage.ru_utime) + ms(usage.ru_stime);
}

// The peer's environment: this one without the OpenBLAS pins (the peer is measured at its best,
// whatever the bench itself was started with), with OPENBLAS_NUM_THREADS=1 (PyTorch's own
// intra-op threads are its --threads), and with glibc's malloc told never to hand memory back to
// the system: by default it unmaps the step's large freed tensors and faults them in again, which
// made the peer's steps bimodal (the median could land on either mode) where with these two
// settings its steps are steady (BENCHMARKS.md). Built before fork: the child only calls exec.
std::vector<std::string> peer_environment() {
  const char* const kDropped[] = {
      "OPENBLAS_CORETYPE=", "OPENBLAS_L2_SIZE=", "OPENBLAS_NUM_THREADS=", "MALLOC_MMAP_THRESHOLD_=",
      "MALLOC_TRIM_THRESHOLD_="};
  std::vector<std::string> env;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    const std::string text = *entry;
    bool dropped = false;
    for (const char* prefix : kDropped)
      dropped = dropped || text.rfind(prefix, 0) == 0;
    if (!dropped) env.push_back(text);
  }
  env.push_back("OPENBLAS_NUM_THREADS=1");
  // 4 GiB: above any allocation the peer makes, so nothing is unmapped or trimmed.
  env.push_back("MALLOC_MMAP_THRESHOLD_=4294967296");
  env.push_back("MALLOC_TRIM_THRESHOLD_=4294967296");
  return env;
}

// Runs one configuration; returns the JSON line ("" on failure, with *error set) and the CPU
// time the child used. pin_cpu >= 0 pins the child to that CPU (taskset -c, done here with
// sched_setaffinity between fork and exec).
std::string run_once(const TorchOptions& options, int threads, bool shaping, int steps, int pin_cpu,
                     std::string* error, double* cpu_ms) {
  std::vector<std::string> args = {
      options.python, options.anchor,        "--threads", std::to_string(threads),
      "--steps",      std::to_string(steps), "--warmup",  std::to_string(options.warmup)};
  if (shaping) args.push_back("--shaping");
  std::vector<char*> argv;
  for (std::string& arg : args)
    argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::vector<std::string> env = peer_environment();
  std::vector<char*> envp;
  for (std::string& entry : env)
    envp.push_back(entry.data());
  envp.push_back(nullptr);
  cpu_set_t one_cpu;
  CPU_ZERO(&one_cpu);
  if (pin_cpu >= 0) CPU_SET(pin_cpu, &one_cpu);

  int fds[2];
  if (::pipe(fds) != 0) {
    *error = "pipe failed";
    return "";
  }
  const double cpu_start = children_cpu_ms();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    *error = "could not start " + options.python;
    return "";
  }
  if (pid == 0) {
    // Async-signal-safe calls only: the bench has other threads.
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    if (pin_cpu >= 0 && ::sched_setaffinity(0, sizeof(one_cpu), &one_cpu) != 0) ::_exit(126);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  std::FILE* pipe = ::fdopen(fds[0], "r");
  std::string json, last;
  char buffer[4096];
  while (pipe != nullptr && std::fgets(buffer, sizeof(buffer), pipe) != nullptr) {
    last = buffer;
    if (std::strstr(buffer, "\"peer\": \"pytorch\"") != nullptr) json = buffer;
  }
  if (pipe != nullptr) {
    std::fclose(pipe);
  } else {
    ::close(fds[0]);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  *cpu_ms = children_cpu_ms() - cpu_start;
  const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (json.empty() || !exited_ok) {
    while (!last.empty() && (last.back() == '\n' || last.back() == '\r'))
      last.pop_back();
    if (WIFEXITED(status) && WEXITSTATUS(status) == 126) last = "cannot pin to the CPU";
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127 && last.empty()) {
      last = "cannot run " + options.python;
    }
    *error = last.empty() ? "the peer printed nothing" : last;
    return "";
  }
  return json;
}

// The CPU a one-thread peer is pinned to: the last one this process may run on (so that on a
// two-core machine it is not the core the shell and its children started on), -1 if unknown.
int pin_target() {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (::sched_getaffinity(0, sizeof(allowed), &allowed) != 0) return -1;
  for (int cpu = CPU_SETSIZE - 1; cpu >= 0; --cpu) {
    if (CPU_ISSET(cpu, &allowed)) return cpu;
  }
  return -1;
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
  results->pinned_cpu = pin_target();
  for (int shaping = 0; shaping < 2; ++shaping) {
    for (int t = 0; t < 2; ++t) {
      std::string error;
      double cpu_ms = 0;
      const int pin = t == 0 ? results->pinned_cpu : -1;
      const std::string line =
          run_once(options, t + 1, shaping == 1, options.steps, pin, &error, &cpu_ms);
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
        if (!run_once(options, 1, shaping == 1, short_steps, pin, &error, &short_cpu_ms).empty()) {
          (shaping == 1 ? results->step_shaping_cpu_ms : results->step_cpu_ms) =
              (cpu_ms - short_cpu_ms) / (options.steps - short_steps);
        }
      }
    }
  }
}

}  // namespace rls::tools::bench
