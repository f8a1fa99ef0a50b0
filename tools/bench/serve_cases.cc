#include "tools/bench/serve_cases.h"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "env/external_environment.h"
#include "env/grid_nav.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/plan.h"
#include "runtime/rng.h"

namespace rls::tools::bench {
namespace {

constexpr const char* kWhat = "rlshape-bench serve";
// train's time-out for one reply (tools/common/external_task.h), so the case fails as a run would.
constexpr int kTimeoutMs = 10000;

// Steps `env` through `actions` (reset after each terminal), observing every frame as the training
// loop does; the CRC32 of every reward, terminal and frame, and the steps per second (the time of
// step, observe and reset only: the CRC is left out of it).
uint32_t walk(Environment& env, const std::vector<int>& actions, double* steps_per_s) {
  std::vector<uint8_t> frame(kFrameBytes);
  uint32_t crc = 0;
  double ms = 0;
  env.reset();
  for (int action : actions) {
    const double start = now_ms();
    const StepResult result = env.step(action);
    env.observe(frame.data());
    if (result.terminal) env.reset();
    ms += now_ms() - start;
    const uint8_t terminal = result.terminal ? 1 : 0;
    crc = crc32(&result.reward, sizeof(result.reward), crc);
    crc = crc32(&terminal, 1, crc);
    crc = crc32(frame.data(), frame.size(), crc);
  }
  *steps_per_s = static_cast<double>(actions.size()) / (ms * 1e-3);
  return crc;
}

bool report_failure(const char* what, const Status& status) {
  if (!status.ok()) std::fprintf(stderr, "%s: %s: %s\n", kWhat, what, status.message());
  return status.ok();
}

}  // namespace

std::string sibling_sim_path() {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) return "";
  self[n] = '\0';
  std::string path(self);
  const size_t slash = path.find_last_of('/');
  path = path.substr(0, slash) + "/../sim/rlshape-sim";
  return ::access(path.c_str(), X_OK) == 0 ? path : "";
}

bool run_serve_case(const ServeOptions& options, ServeResults* results) {
  results->options = options;
  if (options.sim.empty()) {
    results->skipped = "no rlshape-sim beside rlshape-bench (give --serve-sim PATH)";
    return true;
  }
  const GridConfig config = GridConfig::paper(options.grid);
  GridNav grid;
  if (!report_failure("the in-process grid", GridNav::create(config, &grid))) return false;
  std::vector<int> actions(static_cast<size_t>(options.steps));
  Rng rng(1, 0);
  for (int& action : actions)
    action = static_cast<int>(rng.uniform_below(static_cast<uint32_t>(grid.action_count())));

  std::vector<std::string> args = {options.sim, "serve",  "--task",
                                   "grid",      "--grid", std::to_string(options.grid)};
  std::vector<char*> argv;
  for (std::string& arg : args)
    argv.push_back(arg.data());
  argv.push_back(nullptr);
  external::Hello hello;
  if (!report_failure("asking the hello",
                      ExternalEnvironment::probe(argv.data(), kTimeoutMs, &hello))) {
    return false;
  }
  // Each side in its own exactly-planned region, as train binds them.
  Plan grid_plan, pipe_plan;
  GridNav::plan_frame_cache(config, grid_plan);
  ExternalEnvironment::plan(hello, pipe_plan);
  AlignedBuffer grid_region(grid_plan.total_bytes()), pipe_region(pipe_plan.total_bytes());
  Arena grid_arena(grid_region.data(), grid_plan.total_bytes());
  Arena pipe_arena(pipe_region.data(), pipe_plan.total_bytes());
  auto pipe = std::make_unique<ExternalEnvironment>();
  if (!report_failure("the grid's frame cache", grid.bind_frame_cache(grid_arena)) ||
      !report_failure("the pipe's buffers", pipe->bind(hello, pipe_arena)) ||
      !report_failure("starting serve", pipe->start(argv.data(), kTimeoutMs))) {
    return false;
  }
  const uint32_t in_process = walk(grid, actions, &results->in_process_steps_per_s);
  const uint32_t through_pipe = walk(*pipe, actions, &results->pipe_steps_per_s);
  if (!report_failure("stepping through serve", pipe->fault())) return false;
  pipe->stop();
  results->identical = in_process == through_pipe;
  results->ran = true;
  std::fprintf(stderr, "%s: %lld steps: %.0f/s through serve, %.0f/s in-process, %s\n", kWhat,
               static_cast<long long>(options.steps), results->pipe_steps_per_s,
               results->in_process_steps_per_s, results->identical ? "identical" : "DIFFERENT");
  return true;
}

}  // namespace rls::tools::bench
