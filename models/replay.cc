#include "models/replay.h"

#include <cstring>

namespace rls::models {
namespace {

size_t index_buckets(int32_t frame_capacity) {
  // At most half full keeps linear probing short.
  size_t buckets = 16;
  while (buckets < 2 * static_cast<size_t>(frame_capacity))
    buckets *= 2;
  return buckets;
}

// The frame and stack indices: open addressing on a slot's hash, linear probing.
void insert_into(uint32_t* index, size_t mask, const uint64_t* hashes, uint32_t slot) {
  size_t i = static_cast<size_t>(hashes[slot]) & mask;
  while (index[i] != 0)
    i = (i + 1) & mask;
  index[i] = slot + 1;
}

void erase_from(uint32_t* index, size_t mask, const uint64_t* hashes, uint32_t slot) {
  size_t i = static_cast<size_t>(hashes[slot]) & mask;
  while (index[i] != slot + 1)
    i = (i + 1) & mask;
  // Backward-shift deletion keeps every probe chain unbroken without tombstones.
  size_t j = i;
  for (;;) {
    j = (j + 1) & mask;
    if (index[j] == 0) break;
    const size_t home = static_cast<size_t>(hashes[index[j] - 1]) & mask;
    const bool movable = (i <= j) ? (home <= i || home > j) : (home <= i && home > j);
    if (movable) {
      index[i] = index[j];
      i = j;
    }
  }
  index[i] = 0;
}

}  // namespace

void Replay::list_blocks(const ReplayConfig& config, uint32_t transition_phases,
                         BlockList& blocks) {
  const size_t transitions = static_cast<size_t>(config.capacity);
  const size_t frames = static_cast<size_t>(config.frame_capacity);
  blocks.set_phases(transition_phases);
  blocks.add("frame_index", transitions, &frame_index_);
  blocks.add("next_frame_index", transitions, &next_frame_index_);
  blocks.add("actions", transitions, &actions_);
  blocks.add("rewards", transitions, &rewards_);
  blocks.add("terminals", transitions, &terminals_);
  blocks.set_phases(0);
  blocks.add("frames", frames, &frames_, kFrameBytes);
  blocks.add("frame_ref_counts", frames, &ref_counts_);
  blocks.add("frame_hashes", frames, &hashes_);
  if (config.history == 1) blocks.add("frame_potentials", frames, &potentials_);
  blocks.add("free_slots", frames, &free_slots_);
  blocks.add("frame_index_table", index_buckets(config.frame_capacity), &index_);
  if (config.history > 1) {
    const size_t stacks = static_cast<size_t>(config.stack_capacity);
    blocks.add("stack_frames", stacks * static_cast<size_t>(config.history), &stack_frames_);
    blocks.add("stack_ref_counts", stacks, &stack_ref_counts_);
    blocks.add("stack_hashes", stacks, &stack_hashes_);
    blocks.add("stack_potentials", stacks, &stack_potentials_);
    blocks.add("stack_free_slots", stacks, &stack_free_slots_);
    blocks.add("stack_index_table", index_buckets(config.stack_capacity), &stack_index_);
  }
}

Status Replay::validate(const ReplayConfig& config) {
  if (config.capacity < 1 || config.capacity > (int64_t{1} << 31)) {
    return Status::Error(StatusCode::kOutOfRange, "replay: capacity %lld outside 1..2147483648",
                         static_cast<long long>(config.capacity));
  }
  if (config.frame_capacity < 2 || config.frame_capacity > (1 << 28)) {
    return Status::Error(StatusCode::kOutOfRange, "replay: frame capacity %d outside 2..268435456",
                         config.frame_capacity);
  }
  if (config.history < 1 || config.history > kMaxReplayHistory) {
    return Status::Error(StatusCode::kOutOfRange, "replay: history %d outside 1..%d",
                         config.history, kMaxReplayHistory);
  }
  if (config.history > 1 && (config.stack_capacity < 2 || config.stack_capacity > (1 << 28))) {
    return Status::Error(StatusCode::kOutOfRange, "replay: stack capacity %d outside 2..268435456",
                         config.stack_capacity);
  }
  return Status::Ok();
}

void Replay::plan(const ReplayConfig& config, Plan& plan, uint32_t transition_phases) {
  // Only the sizes are read: the targets of a scratch object are never written.
  Replay sizing;
  BlockList blocks("replay");
  sizing.list_blocks(config, transition_phases, blocks);
  blocks.plan(plan);
}

Status Replay::bind(const ReplayConfig& config, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config));
  config_ = config;
  BlockList blocks("replay");
  list_blocks(config, 0, blocks);
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  index_mask_ = index_buckets(config.frame_capacity) - 1;
  stack_index_mask_ = config.history > 1 ? index_buckets(config.stack_capacity) - 1 : 0;
  clear();
  return Status::Ok();
}

void Replay::clear() {
  size_ = 0;
  head_ = 0;
  frames_in_use_ = 0;
  free_count_ = config_.frame_capacity;
  // Hand out low slots first so a checkpoint of a young replay is mostly zeros.
  for (int32_t i = 0; i < config_.frame_capacity; ++i) {
    free_slots_[i] = static_cast<uint32_t>(config_.frame_capacity - 1 - i);
    ref_counts_[i] = 0;
    if (potentials_ != nullptr) potentials_[i] = 0.0f;
    hashes_[i] = 0;
  }
  std::memset(index_, 0, (index_mask_ + 1) * sizeof(uint32_t));
  stacks_in_use_ = 0;
  stack_free_count_ = 0;
  if (config_.history == 1) return;
  stack_free_count_ = config_.stack_capacity;
  for (int32_t i = 0; i < config_.stack_capacity; ++i) {
    stack_free_slots_[i] = static_cast<uint32_t>(config_.stack_capacity - 1 - i);
    stack_ref_counts_[i] = 0;
    stack_potentials_[i] = 0.0f;
    stack_hashes_[i] = 0;
  }
  std::memset(stack_frames_, 0,
              static_cast<size_t>(config_.stack_capacity) * config_.history * sizeof(uint32_t));
  std::memset(stack_index_, 0, (stack_index_mask_ + 1) * sizeof(uint32_t));
}

uint64_t Replay::hash_frame(const uint8_t* frame) const {
  // 64-bit multiply-rotate over 8-byte words: fast, and collisions only cost a byte compare.
  uint64_t hash = 0x9E3779B97F4A7C15ull;
  static_assert(kFrameBytes % 8 == 0, "frames hash in whole words");
  for (int i = 0; i < kFrameBytes; i += 8) {
    uint64_t word;
    std::memcpy(&word, frame + i, 8);
    hash = (hash ^ word) * 0xFF51AFD7ED558CCDull;
    hash ^= hash >> 29;
  }
  return hash;
}

uint32_t Replay::find(const uint8_t* frame, uint64_t hash, size_t* bucket) const {
  size_t i = static_cast<size_t>(hash) & index_mask_;
  while (index_[i] != 0) {
    const uint32_t slot = index_[i] - 1;
    if (hashes_[slot] == hash && std::memcmp(this->frame(slot), frame, kFrameBytes) == 0) {
      *bucket = i;
      return slot;
    }
    i = (i + 1) & index_mask_;
  }
  *bucket = i;  // the empty bucket where the frame would go
  return kNoSlot;
}

Status Replay::acquire_frame(const uint8_t* frame, uint32_t* slot, bool* is_new) {
  const uint64_t hash = hash_frame(frame);
  size_t bucket = 0;
  uint32_t found = find(frame, hash, &bucket);
  if (found != kNoSlot) {
    ++ref_counts_[found];
    *slot = found;
    *is_new = false;
    return Status::Ok();
  }
  if (free_count_ == 0) {
    return Status::Error(
        StatusCode::kOutOfMemory,
        "replay: all %s frame slots hold distinct frames; raise the frame capacity",
        grouped(static_cast<uint64_t>(config_.frame_capacity)).text);
  }
  found = free_slots_[--free_count_];
  std::memcpy(frames_ + static_cast<size_t>(found) * kFrameBytes, frame, kFrameBytes);
  hashes_[found] = hash;
  ref_counts_[found] = 1;
  if (potentials_ != nullptr) potentials_[found] = 0.0f;
  index_[bucket] = found + 1;
  ++frames_in_use_;
  *slot = found;
  *is_new = true;
  return Status::Ok();
}

void Replay::release_frame(uint32_t slot) {
  if (--ref_counts_[slot] != 0) return;
  erase_from(index_, index_mask_, hashes_, slot);
  free_slots_[free_count_++] = slot;
  --frames_in_use_;
}

uint64_t Replay::hash_stack(const uint32_t* frame_slots) const {
  uint64_t hash = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < config_.history; ++i) {
    hash = (hash ^ frame_slots[i]) * 0xFF51AFD7ED558CCDull;
    hash ^= hash >> 29;
  }
  return hash;
}

uint32_t Replay::find_stack(const uint32_t* frame_slots, uint64_t hash, size_t* bucket) const {
  const size_t bytes = static_cast<size_t>(config_.history) * sizeof(uint32_t);
  size_t i = static_cast<size_t>(hash) & stack_index_mask_;
  while (stack_index_[i] != 0) {
    const uint32_t slot = stack_index_[i] - 1;
    if (stack_hashes_[slot] == hash && std::memcmp(stack(slot), frame_slots, bytes) == 0) {
      *bucket = i;
      return slot;
    }
    i = (i + 1) & stack_index_mask_;
  }
  *bucket = i;
  return kNoSlot;
}

Status Replay::acquire_stack(const uint32_t* frame_slots, uint32_t* slot, bool* is_new) {
  if (config_.history == 1) {
    return Status::Error(StatusCode::kFailedPrecondition, "replay: stacks need a history above 1");
  }
  const uint64_t hash = hash_stack(frame_slots);
  size_t bucket = 0;
  uint32_t found = find_stack(frame_slots, hash, &bucket);
  if (found != kNoSlot) {
    ++stack_ref_counts_[found];
    *slot = found;
    *is_new = false;
    return Status::Ok();
  }
  if (stack_free_count_ == 0) {
    return Status::Error(
        StatusCode::kOutOfMemory,
        "replay: all %s stack slots hold distinct frame histories; raise the stack capacity",
        grouped(static_cast<uint64_t>(config_.stack_capacity)).text);
  }
  found = stack_free_slots_[--stack_free_count_];
  uint32_t* frames = stack_frames_ + static_cast<size_t>(found) * config_.history;
  for (int i = 0; i < config_.history; ++i) {
    frames[i] = frame_slots[i];
    ++ref_counts_[frame_slots[i]];
  }
  stack_hashes_[found] = hash;
  stack_ref_counts_[found] = 1;
  stack_potentials_[found] = 0.0f;
  stack_index_[bucket] = found + 1;
  ++stacks_in_use_;
  *slot = found;
  *is_new = true;
  return Status::Ok();
}

void Replay::release_stack(uint32_t slot) {
  if (--stack_ref_counts_[slot] != 0) return;
  erase_from(stack_index_, stack_index_mask_, stack_hashes_, slot);
  stack_free_slots_[stack_free_count_++] = slot;
  --stacks_in_use_;
  const uint32_t* frames = stack(slot);
  for (int i = 0; i < config_.history; ++i)
    release_frame(frames[i]);
}

void Replay::release_state(uint32_t slot) {
  if (config_.history == 1) {
    release_frame(slot);
  } else {
    release_stack(slot);
  }
}

void Replay::state_frames(uint32_t slot, const uint8_t** out) const {
  if (config_.history == 1) {
    out[0] = frame(slot);
    return;
  }
  const uint32_t* frames = stack(slot);
  for (int i = 0; i < config_.history; ++i)
    out[i] = frame(frames[i]);
}

void Replay::add(uint32_t frame_slot, int32_t action, float reward, bool terminal,
                 uint32_t next_slot) {
  uint32_t* refs = config_.history == 1 ? ref_counts_ : stack_ref_counts_;
  if (size_ == config_.capacity) {
    release_state(frame_index_[head_]);
    release_state(next_frame_index_[head_]);
  } else {
    ++size_;
  }
  ++refs[frame_slot];
  ++refs[next_slot];
  frame_index_[head_] = frame_slot;
  next_frame_index_[head_] = next_slot;
  actions_[head_] = static_cast<uint8_t>(action);
  rewards_[head_] = reward;
  terminals_[head_] = terminal ? 1 : 0;
  head_ = (head_ + 1) % config_.capacity;
}

Status Replay::sample(int batch, Rng& rng, TransitionBatch* out) const {
  if (batch < 1 || batch > TransitionBatch::kMaxBatch) {
    return Status::Error(StatusCode::kOutOfRange, "replay: batch %d outside 1..%d", batch,
                         TransitionBatch::kMaxBatch);
  }
  if (size_ == 0) return Status::Error(StatusCode::kFailedPrecondition, "replay: empty");
  out->size = batch;
  const size_t history = static_cast<size_t>(config_.history);
  const float* potentials = potentials_of_states();
  for (int b = 0; b < batch; ++b) {
    // Capacities above 2^32 are rejected by validate(), so one 32-bit draw covers the range.
    const int64_t i = rng.uniform_below(static_cast<uint32_t>(size_));
    const uint32_t s = frame_index_[i];
    const uint32_t s_next = next_frame_index_[i];
    state_frames(s, out->frames + b * history);
    state_frames(s_next, out->next_frames + b * history);
    out->frame_slots[b] = s;
    out->next_frame_slots[b] = s_next;
    out->actions[b] = actions_[i];
    out->rewards[b] = rewards_[i];
    out->terminals[b] = terminals_[i];
    out->potentials[b] = potentials[s];
    out->next_potentials[b] = potentials[s_next];
  }
  return Status::Ok();
}

Replay::View Replay::view() const {
  return View{size_,
              head_,
              config_.frame_capacity,
              frames_in_use_,
              frame_index_,
              next_frame_index_,
              actions_,
              rewards_,
              terminals_,
              frames_,
              ref_counts_,
              potentials_,
              config_.history,
              config_.stack_capacity,
              stack_frames_,
              stack_ref_counts_,
              stack_potentials_};
}

Status Replay::restore(int64_t size, int64_t head) {
  if (size < 0 || size > config_.capacity || head < 0 || head >= config_.capacity ||
      (size < config_.capacity && head != size)) {
    return Status::Error(StatusCode::kDataLoss,
                         "replay: size %lld / head %lld inconsistent with capacity %lld",
                         static_cast<long long>(size), static_cast<long long>(head),
                         static_cast<long long>(config_.capacity));
  }
  size_ = size;
  head_ = head;
  std::memset(index_, 0, (index_mask_ + 1) * sizeof(uint32_t));
  free_count_ = 0;
  frames_in_use_ = 0;
  for (int32_t slot = config_.frame_capacity - 1; slot >= 0; --slot) {
    if (ref_counts_[slot] == 0) {
      free_slots_[free_count_++] = static_cast<uint32_t>(slot);
      continue;
    }
    hashes_[slot] = hash_frame(frame(static_cast<uint32_t>(slot)));
    insert_into(index_, index_mask_, hashes_, static_cast<uint32_t>(slot));
    ++frames_in_use_;
  }
  const uint32_t states = static_cast<uint32_t>(state_capacity());
  const uint32_t* state_refs = config_.history == 1 ? ref_counts_ : stack_ref_counts_;
  if (config_.history > 1) {
    std::memset(stack_index_, 0, (stack_index_mask_ + 1) * sizeof(uint32_t));
    stack_free_count_ = 0;
    stacks_in_use_ = 0;
    for (int32_t slot = config_.stack_capacity - 1; slot >= 0; --slot) {
      const uint32_t s = static_cast<uint32_t>(slot);
      if (stack_ref_counts_[s] == 0) {
        stack_free_slots_[stack_free_count_++] = s;
        continue;
      }
      // A live stack must name live frames, and no two slots the same history.
      const uint32_t* frames = stack(s);
      for (int i = 0; i < config_.history; ++i) {
        if (frames[i] >= static_cast<uint32_t>(config_.frame_capacity) ||
            ref_counts_[frames[i]] == 0) {
          return Status::Error(StatusCode::kDataLoss, "replay: stack %u refers to a missing frame",
                               s);
        }
      }
      stack_hashes_[s] = hash_stack(frames);
      size_t bucket = 0;
      if (find_stack(frames, stack_hashes_[s], &bucket) != kNoSlot) {
        return Status::Error(StatusCode::kDataLoss, "replay: stack %u is stored twice", s);
      }
      stack_index_[bucket] = s + 1;
      ++stacks_in_use_;
    }
  }
  // Every transition must point at a live slot, or the file lied about its references.
  for (int64_t i = 0; i < size_; ++i) {
    const uint32_t a = frame_index_[i];
    const uint32_t b = next_frame_index_[i];
    if (a >= states || b >= states || state_refs[a] == 0 || state_refs[b] == 0 ||
        actions_[i] > 15) {
      return Status::Error(StatusCode::kDataLoss,
                           "replay: transition %lld refers to a missing frame or action",
                           static_cast<long long>(i));
    }
  }
  return Status::Ok();
}

}  // namespace rls::models
