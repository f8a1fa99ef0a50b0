// Replay memory that stores every distinct frame once. Transitions refer to states by slot (the s'
// of step t is the s of step t+1, and a grid has only N*N distinct images), frames are found by
// content (hash, then a byte compare), and each state slot caches max_a P(state, a), computed once
// when the state is first stored (P is frozen during RL). Slots are reference counted: a frame is
// freed when the last transition (or pin) that uses it goes.
//
// A state is what the agent sees: its last K frames (the history, ReplayConfig::history). At
// K = 1 a state is a frame and its slot is the frame's. At K > 1 a state is a stack: K frame
// slots, oldest first, itself stored once by content in a second table (a transition costs the
// same 14 bytes at any K; a distinct stack K * 4 bytes plus its bookkeeping), and each stack holds
// one reference on each of its K frames.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/status.h"

namespace rls::models {

struct ReplayConfig {
  int64_t capacity = 1000000;  // transitions
  int32_t frame_capacity = 0;  // distinct frames held at once (the grid needs N*N)
  int history = 1;             // frames per state (K)
  int32_t stack_capacity = 0;  // distinct states held at once when K > 1 (unused at K = 1)
};

constexpr int kMaxReplayHistory = 8;

struct TransitionBatch {
  static constexpr int kMaxBatch = 256;
  int size = 0;
  // Item b's state is frames[b * K .. b * K + K - 1], oldest first (K = the replay's history).
  const uint8_t* frames[kMaxBatch * kMaxReplayHistory];
  const uint8_t* next_frames[kMaxBatch * kMaxReplayHistory];
  uint32_t frame_slots[kMaxBatch];  // the replay's state slots of the items' s and s'
  uint32_t next_frame_slots[kMaxBatch];
  int32_t actions[kMaxBatch];
  float rewards[kMaxBatch];
  uint8_t terminals[kMaxBatch];
  float potentials[kMaxBatch];       // max P(s), cached per state
  float next_potentials[kMaxBatch];  // max P(s'), cached
};

class Replay {
 public:
  static constexpr uint32_t kNoSlot = 0xFFFFFFFFu;

  static Status validate(const ReplayConfig& config);
  // transition_phases: the phases (Plan::set_phases) of the transitions' blocks (frame_index,
  // next_frame_index, actions, rewards, terminals), which hold nothing until the first add();
  // 0: the plan's. The frames' blocks live in the plan's phases.
  static void plan(const ReplayConfig& config, Plan& plan, uint32_t transition_phases = 0);
  Status bind(const ReplayConfig& config, Arena& arena);
  void clear();

  // Finds or stores a frame and takes one reference to it (the caller's pin). *is_new tells the
  // caller to compute and set the frame's potential.
  Status acquire_frame(const uint8_t* frame, uint32_t* slot, bool* is_new);
  // Drops a reference taken by acquire_frame; the slot is freed at zero.
  void release_frame(uint32_t slot);
  const uint8_t* frame(uint32_t slot) const {
    return frames_ + static_cast<size_t>(slot) * kFrameBytes;
  }

  // K > 1: finds or stores the stack of frame slots frame_slots[0..K-1] and takes one reference
  // to it (the caller's pin); a new stack takes one reference on each of its frames. *is_new
  // tells the caller to compute and set the state's potential.
  Status acquire_stack(const uint32_t* frame_slots, uint32_t* slot, bool* is_new);
  // A reference to a state slot (a frame at K = 1, a stack above) dropped; freed at zero.
  void release_state(uint32_t slot);
  // The K frames of a state, oldest first, into out[0..K-1].
  void state_frames(uint32_t slot, const uint8_t** out) const;
  // The frame slots of a stack (K > 1).
  const uint32_t* stack(uint32_t slot) const {
    return stack_frames_ + static_cast<size_t>(slot) * static_cast<size_t>(config_.history);
  }
  void set_potential(uint32_t slot, float max_potential) {
    potentials_of_states()[slot] = max_potential;
  }
  float potential(uint32_t slot) const { return potentials_of_states()[slot]; }
  int history() const { return config_.history; }
  // How many state slots there are: the frame capacity at K = 1, the stack capacity above.
  int32_t state_capacity() const {
    return config_.history == 1 ? config_.frame_capacity : config_.stack_capacity;
  }

  // Appends a transition (overwriting the oldest when full); takes a reference to both states.
  void add(uint32_t frame_slot, int32_t action, float reward, bool terminal, uint32_t next_slot);

  // Draws `batch` transitions uniformly with replacement.
  Status sample(int batch, Rng& rng, TransitionBatch* out) const;

  int64_t size() const { return size_; }
  int64_t capacity() const { return config_.capacity; }
  int32_t frames_in_use() const { return frames_in_use_; }
  int32_t stacks_in_use() const { return stacks_in_use_; }

  // What a checkpoint stores and restores: the transitions in ring order (their state slots), the
  // frame slots, and at K > 1 the stack slots (each its K frame slots, its count and potential;
  // potentials is then null, as frames hold none).
  struct View {
    int64_t size, head;
    int32_t frame_capacity, frames_in_use;
    uint32_t* frame_index;
    uint32_t* next_frame_index;
    uint8_t* actions;
    float* rewards;
    uint8_t* terminals;
    uint8_t* frames;
    uint32_t* ref_counts;
    float* potentials;
    int history;
    int32_t stack_capacity;
    uint32_t* stack_frames;
    uint32_t* stack_ref_counts;
    float* stack_potentials;
  };
  View view() const;
  // After a checkpoint wrote the arrays back: sets the counters and rebuilds the hash indices.
  Status restore(int64_t size, int64_t head);

 private:
  // The blocks plan() and bind() both walk, each carved into the member it names.
  void list_blocks(const ReplayConfig& config, uint32_t transition_phases, BlockList& blocks);
  uint64_t hash_frame(const uint8_t* frame) const;
  uint32_t find(const uint8_t* frame, uint64_t hash, size_t* bucket) const;
  uint64_t hash_stack(const uint32_t* frame_slots) const;
  uint32_t find_stack(const uint32_t* frame_slots, uint64_t hash, size_t* bucket) const;
  void release_stack(uint32_t slot);
  float* potentials_of_states() const {
    return config_.history == 1 ? potentials_ : stack_potentials_;
  }

  ReplayConfig config_;
  // Transitions, struct of arrays.
  uint32_t* frame_index_ = nullptr;
  uint32_t* next_frame_index_ = nullptr;
  uint8_t* actions_ = nullptr;
  float* rewards_ = nullptr;
  uint8_t* terminals_ = nullptr;
  int64_t size_ = 0;
  int64_t head_ = 0;  // next write position
  // Frame slots.
  uint8_t* frames_ = nullptr;
  uint32_t* ref_counts_ = nullptr;
  uint64_t* hashes_ = nullptr;
  float* potentials_ = nullptr;
  uint32_t* free_slots_ = nullptr;  // a stack of free slot numbers
  int32_t free_count_ = 0;
  int32_t frames_in_use_ = 0;
  // Open-addressing index from content hash to slot (+1; 0 = empty), linear probing.
  uint32_t* index_ = nullptr;
  size_t index_mask_ = 0;
  // Stack slots (K > 1), the same structure over K frame slots each.
  uint32_t* stack_frames_ = nullptr;
  uint32_t* stack_ref_counts_ = nullptr;
  uint64_t* stack_hashes_ = nullptr;
  float* stack_potentials_ = nullptr;
  uint32_t* stack_free_slots_ = nullptr;
  int32_t stack_free_count_ = 0;
  int32_t stacks_in_use_ = 0;
  uint32_t* stack_index_ = nullptr;
  size_t stack_index_mask_ = 0;
};

}  // namespace rls::models
