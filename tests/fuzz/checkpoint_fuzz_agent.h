// The agent the checkpoint fuzz target loads into and make_seeds saves its seeds from: the
// smallest a checkpoint can come from (no P, SGD's single state word per parameter, a replay of
// 8 transitions over 4 frame slots), with its networks and optimiser state zeroed. Those blocks
// are most of a checkpoint (about 20 MB of floats the loader copies unchecked), so the seeds and
// the fuzz inputs leave them out: `bulk_offset` is where they start in a checkpoint's bytes and
// `bulk_bytes` how long they are; the target reads zeros there.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "models/agent.h"
#include "models/checkpoint.h"
#include "models/optimizer.h"
#include "runtime/arena.h"
#include "runtime/byte_stream.h"
#include "runtime/plan.h"

namespace rls::fuzz {

constexpr models::CheckpointField kCheckpointTaskFields[] = {{"grid_size", 2},
                                                             {"steps_per_epoch", 300}};
constexpr int kCheckpointTaskFieldCount = 2;

inline models::AgentConfig checkpoint_agent_config() {
  models::AgentConfig config;
  config.actions = 5;
  config.batch = 4;
  config.replay.capacity = 8;
  config.replay.frame_capacity = 4;
  config.replay_start = 4;
  config.shaping = false;
  config.init_q_from_p = false;
  config.q_optimizer = models::nesterov_sgd_defaults();
  return config;
}

// Records where the big writes (the float blocks) of a save fall.
class BulkFinder final : public ByteSink {
 public:
  Status write(const void* data, size_t bytes) override {
    if (bytes >= 65536) {
      if (bulk_bytes == 0) bulk_offset = size;
      if (bulk_offset + bulk_bytes != size) std::abort();  // one run of blocks
      bulk_bytes += bytes;
    }
    size += bytes;
    return Status::Ok();
  }
  uint64_t size = 0;
  uint64_t bulk_offset = 0;
  uint64_t bulk_bytes = 0;
};

struct CheckpointRig {
  CheckpointRig() {
    config = checkpoint_agent_config();
    models::Agent::plan(config, plan);
    if (!plan.status().ok()) std::abort();
    region = static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64));
    arena = Arena(region, plan.total_bytes());
    if (!agent.bind(config, arena).ok()) std::abort();
    zero_bulk();
    BulkFinder finder;
    if (!models::save_checkpoint(agent, models::ProtocolState(), kCheckpointTaskFields,
                                 kCheckpointTaskFieldCount, finder)
             .ok()) {
      std::abort();
    }
    bulk_offset = finder.bulk_offset;
    bulk_bytes = finder.bulk_bytes;
  }
  ~CheckpointRig() { std::free(region); }

  void zero_bulk() {
    models::Optimizer& optimizer = agent.q_optimizer();
    std::fill(optimizer.state(), optimizer.state() + optimizer.state_count(), 0.0f);
    const size_t n = agent.q().parameter_count();
    std::fill(agent.q().parameters(), agent.q().parameters() + n, 0.0f);
    std::fill(agent.q_target().parameters(), agent.q_target().parameters() + n, 0.0f);
  }

  models::AgentConfig config;
  Plan plan;
  uint8_t* region = nullptr;
  Arena arena;
  models::Agent agent;
  uint64_t bulk_offset = 0;
  uint64_t bulk_bytes = 0;
};

}  // namespace rls::fuzz
