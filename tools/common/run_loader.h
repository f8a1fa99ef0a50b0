// Reads a training run back (rlshape-sim train --out RUN_DIR): the run's saved flags give its
// options; for its networks an Agent is bound with them and the run's checkpoint is loaded into it
// with the same checks a resumed run makes. Host only.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "models/agent.h"
#include "runtime/status.h"
#include "tools/common/run_options.h"

namespace rls::tools {

// The options of the run in `run_dir`, its args file parsed exactly as `train --resume` parses it
// (so an agent built from them matches the checkpoint); `args`, unless null, gets the flags as
// saved. A bad flag is also reported on `errors` (null: nowhere) as "<command>: --flag ...".
Status read_saved_options(const std::string& run_dir, const std::string& command, std::FILE* errors,
                          RunOptions* options,
                          std::vector<std::pair<std::string, std::string>>* args);

struct LoadedRun {
  TaskChoice task;  // the task the run trained on
  int actions = 0;
  int history = 1;  // frames per input (the run's --history; absent in its args: 1)
  Algo algo = Algo::kDqn;
  bool has_potential = false;  // P exists (shaping or init-q-from-p) and was trained
  std::vector<float> q;        // Q's parameters (rlshape's layout for `history`); DQN runs
  // An A2C or A3C run's policy (A3C's shared parameters): the trunk and the logits, Table I's
  // layout with `actions` outputs (the value's row of the output layer left out), so it exports and
  // acts as a Q network does.
  std::vector<float> pi;
  std::vector<float> p;                                   // P's, empty unless has_potential
  std::vector<std::pair<std::string, std::string>> args;  // the run's flags
};

// A bad saved flag is reported on stderr as "<command>: <args file>: --flag ...".
Status load_run(const std::string& run_dir, LoadedRun* out,
                const std::string& command = "rlshape-export");

}  // namespace rls::tools
