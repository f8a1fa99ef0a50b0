// What `rlshape-sim train` shows at a terminal: the progress line rewritten in place during an
// epoch and the line each epoch leaves. Logs and pipes get neither (train_main decides).
#pragma once

#include <chrono>
#include <cstdint>

#include "models/agent.h"
#include "models/protocol.h"
#include "tools/common/run_options.h"

namespace rls::tools::sim {

// The context of print_progress: what it reads, all owned by the run.
struct Progress {
  const RunOptions* options;
  const models::ProtocolState* protocol;
  const models::Agent* agent;
  std::chrono::steady_clock::time_point started;
  int64_t env_steps_at_start;
};

// ProtocolOptions::on_progress; `context` is a Progress.
extern "C" void print_progress(void* context, int64_t step_in_epoch);

// The finished epoch's line, over the progress line; `seconds` is the epoch's wall time.
void print_epoch_line(const models::EpochResult& result, const RunOptions& options, double seconds);

}  // namespace rls::tools::sim
