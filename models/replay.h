// Replay memory that stores every distinct frame once. Transitions refer to frames by slot (the s'
// of step t is the s of step t+1, and a grid has only N*N distinct images), frames are found by
// content (hash, then a byte compare), and each frame slot caches max_a P(frame, a), computed once
// when the frame is first stored (P is frozen during RL). Slots are reference counted: a frame is
// freed when the last transition (or pin) that uses it goes.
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
};

struct TransitionBatch {
  static constexpr int kMaxBatch = 256;
  int size = 0;
  const uint8_t* frames[kMaxBatch];
  const uint8_t* next_frames[kMaxBatch];
  uint32_t frame_slots[kMaxBatch];  // the replay slots of frames[] and next_frames[]
  uint32_t next_frame_slots[kMaxBatch];
  int32_t actions[kMaxBatch];
  float rewards[kMaxBatch];
  uint8_t terminals[kMaxBatch];
  float potentials[kMaxBatch];       // max P(s), cached
  float next_potentials[kMaxBatch];  // max P(s'), cached
};

class Replay {
 public:
  static constexpr uint32_t kNoSlot = 0xFFFFFFFFu;

  static Status validate(const ReplayConfig& config);
  static void plan(const ReplayConfig& config, Plan& plan);
  Status bind(const ReplayConfig& config, Arena& arena);
  void clear();

  // Finds or stores a frame and takes one reference to it (the caller's pin). *is_new tells the
  // caller to compute and set the frame's potential.
  Status acquire_frame(const uint8_t* frame, uint32_t* slot, bool* is_new);
  // Drops a reference taken by acquire_frame; the slot is freed at zero.
  void release_frame(uint32_t slot);
  void set_potential(uint32_t slot, float max_potential) { potentials_[slot] = max_potential; }
  float potential(uint32_t slot) const { return potentials_[slot]; }
  const uint8_t* frame(uint32_t slot) const {
    return frames_ + static_cast<size_t>(slot) * kFrameBytes;
  }

  // Appends a transition (overwriting the oldest when full); takes a reference to both frames.
  void add(uint32_t frame_slot, int32_t action, float reward, bool terminal, uint32_t next_slot);

  // Draws `batch` transitions uniformly with replacement.
  Status sample(int batch, Rng& rng, TransitionBatch* out) const;

  int64_t size() const { return size_; }
  int64_t capacity() const { return config_.capacity; }
  int32_t frames_in_use() const { return frames_in_use_; }

  // What a checkpoint stores and restores: the transitions in ring order and the frame slots.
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
  };
  View view() const;
  // After a checkpoint wrote the arrays back: sets the counters and rebuilds the hash index.
  Status restore(int64_t size, int64_t head);

 private:
  // The blocks plan() and bind() both walk, each carved into the member it names.
  void list_blocks(const ReplayConfig& config, BlockList& blocks);
  uint64_t hash_frame(const uint8_t* frame) const;
  uint32_t find(const uint8_t* frame, uint64_t hash, size_t* bucket) const;
  void erase_from_index(uint32_t slot);
  void insert_into_index(uint32_t slot);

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
};

}  // namespace rls::models
