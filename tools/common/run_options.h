// The options of a training run, shared by `train` (which runs it), `plan` (which prints its
// memory plan) and everything that reads a run back (the run loader, the bench's epochs): flag
// specs, parsing with range checks, and the configs they produce.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "models/a2c.h"
#include "models/agent.h"
#include "models/checkpoint.h"
#include "models/protocol.h"
#include "tools/common/algo_options.h"
#include "tools/common/flags.h"
#include "tools/common/task.h"

namespace rls::tools {

struct RunOptions {
  TaskChoice task;
  Algo algo = Algo::kDqn;
  models::AgentConfig agent;
  models::A2cConfig a2c;  // --algo a2c
  models::ProtocolConfig protocol;
  int64_t epochs = 1000;
  int threads = 1;
  // --kernels as given ("" when not): checked by read_run_options, applied by the command before
  // it plans (apply_kernel_choice, which also reads RLS_KERNELS).
  std::string kernels;
  int32_t demo_episodes = 5;  // 0 when P learns from --demos
  // --demos DIR (empty: the teacher's episodes; train makes it absolute), the pairs it holds and
  // the CRC32 of its two files: read from the files, or taken from the run's args
  // (--demos-pairs, --demos-crc32), which train checks against the files.
  std::string demos;
  int64_t demo_pairs = 0;
  bool demo_crc32_known = false;
  uint32_t demo_frames_crc32 = 0;
  uint32_t demo_actions_crc32 = 0;
  std::string out;
  bool resume = false;
  bool quiet = false;
};

std::vector<FlagSpec> run_flag_specs(bool with_output_flags);

// Fills `options` from parsed flags; false after printing a one-line error.
bool read_run_options(const Flags& flags, RunOptions* options);

// The task's fields a run's checkpoint records beside the agent's own configuration; a checkpoint
// loads only into a run whose fields match. Shared by train and by everything that reads a run.
std::vector<models::CheckpointField> checkpoint_task_fields(const RunOptions& options);

// The replay's stack slots for `agent`'s history on a task of `states` distinct states.
int32_t stack_capacity(const models::AgentConfig& agent, int32_t states);

// "adaptive(sum)" or "static(500)".
std::string target_update_text(const models::AgentConfig& agent);

}  // namespace rls::tools
