// Reads the networks of a training run (rlshape-sim train --out RUN_DIR): the run's flags from
// RUN_DIR/args give the configuration, an Agent is bound with it, and RUN_DIR/checkpoint is loaded
// into it with the same checks a resumed run makes. Host only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "models/agent.h"
#include "runtime/status.h"

namespace rls::exporter {

struct LoadedRun {
  int grid = 0;
  int actions = 0;
  bool has_potential = false;  // P exists (shaping or init-q-from-p) and was trained
  std::vector<float> q;        // Q's parameters (rlshape's layout)
  std::vector<float> p;        // P's, empty unless has_potential
  std::vector<std::pair<std::string, std::string>> args;  // the run's flags
};

Status load_run(const std::string& run_dir, LoadedRun* out);

}  // namespace rls::exporter
