// The environment through the pipe: `rlshape-sim serve --task grid --grid 15` spoken to over the
// protocol of docs/PROTOCOL.md (ExternalEnvironment, as `train --task external` runs it) against
// the same grid stepped in-process, on one fixed sequence of random actions. Environment steps
// per second on each side, and whether the two gave the same rewards, terminals and frames.
#pragma once

#include <cstdint>
#include <string>

#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

struct ServeOptions {
  std::string sim;        // the rlshape-sim to serve the grid; empty: the case is skipped
  int64_t steps = 20000;  // environment steps on each side
  int grid = 15;
};

struct ServeResults {
  ServeOptions options;
  bool ran = false;
  std::string skipped;                 // why the case did not run, when it did not
  double pipe_steps_per_s = kMissing;  // step, observe and reset at terminals through serve
  double in_process_steps_per_s = kMissing;
  bool identical = false;  // same rewards, terminals and frames on both sides
};

// The rlshape-sim beside this rlshape-bench (../sim/rlshape-sim from its folder), or "".
std::string sibling_sim_path();

// Runs the case; false (after printing why) when the program fails mid-run.
bool run_serve_case(const ServeOptions& options, ServeResults* results);

}  // namespace rls::tools::bench
