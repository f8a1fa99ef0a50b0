// A training run's summary.json: the whole configuration, the outcome and the run's resource
// counts (heap after startup, arena planned and high-water), written atomically.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "models/agent.h"
#include "models/protocol.h"
#include "tools/common/run_options.h"

namespace rls::tools::sim {

struct RunRecord {
  const RunOptions* options;
  size_t planned = 0;
  size_t high_water = 0;
  uint64_t heap_after_startup = 0;
  double wall_seconds = 0;
  models::ProtocolState protocol;
  const models::AgentCounters* counters = nullptr;
  models::PotentialReport potential;
  bool potential_reported = false;
  bool interrupted = false;
  bool resumed = false;
  // Resumed mid-episode on a task that cannot restore its state: the episode restarted.
  bool episode_restarted = false;
};

bool write_summary(const std::string& path, const RunRecord& run);

// The parts every algorithm's summary shares, as JSON lines: the task (the grid's size, the map
// and its CRCs, or the external program and whether a resume restarted its episode), and the
// resources (heap after startup, arena, kernel path and table, threads).
std::string summary_task_fields(const RunOptions& options, bool episode_restarted);
std::string summary_resource_fields(const RunOptions& options, size_t planned, size_t high_water,
                                    uint64_t heap_after_startup);
// A float as the shortest text that reads back to the same float ("0.02", not "0.0199999996").
std::string real_text(float value);

// P's report (p_final_loss, p_teacher_agreement, p_samples) from a summary.json written by
// write_summary, the same floats bit for bit (they are written as text that reads back to them);
// a resumed run, which does not train P again, carries it on. False, *report untouched, when the
// file is missing or lacks any of the three.
bool read_summary_potential(const std::string& path, models::PotentialReport* report);

}  // namespace rls::tools::sim
