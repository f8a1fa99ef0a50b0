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

}  // namespace

void Replay::list_blocks(const ReplayConfig& config, BlockList& blocks) {
  const size_t transitions = static_cast<size_t>(config.capacity);
  const size_t frames = static_cast<size_t>(config.frame_capacity);
  blocks.add("frame_index", transitions, &frame_index_);
  blocks.add("next_frame_index", transitions, &next_frame_index_);
  blocks.add("actions", transitions, &actions_);
  blocks.add("rewards", transitions, &rewards_);
  blocks.add("terminals", transitions, &terminals_);
  blocks.add("frames", frames, &frames_, kFrameBytes);
  blocks.add("frame_ref_counts", frames, &ref_counts_);
  blocks.add("frame_hashes", frames, &hashes_);
  blocks.add("frame_potentials", frames, &potentials_);
  blocks.add("free_slots", frames, &free_slots_);
  blocks.add("frame_index_table", index_buckets(config.frame_capacity), &index_);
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
  return Status::Ok();
}

void Replay::plan(const ReplayConfig& config, Plan& plan) {
  // Only the sizes are read: the targets of a scratch object are never written.
  Replay sizing;
  BlockList blocks("replay");
  sizing.list_blocks(config, blocks);
  blocks.plan(plan);
}

Status Replay::bind(const ReplayConfig& config, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config));
  config_ = config;
  BlockList blocks("replay");
  list_blocks(config, blocks);
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  index_mask_ = index_buckets(config.frame_capacity) - 1;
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
    potentials_[i] = 0.0f;
    hashes_[i] = 0;
  }
  std::memset(index_, 0, (index_mask_ + 1) * sizeof(uint32_t));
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

void Replay::insert_into_index(uint32_t slot) {
  size_t i = static_cast<size_t>(hashes_[slot]) & index_mask_;
  while (index_[i] != 0)
    i = (i + 1) & index_mask_;
  index_[i] = slot + 1;
}

void Replay::erase_from_index(uint32_t slot) {
  size_t i = static_cast<size_t>(hashes_[slot]) & index_mask_;
  while (index_[i] != slot + 1)
    i = (i + 1) & index_mask_;
  // Backward-shift deletion keeps every probe chain unbroken without tombstones.
  size_t j = i;
  for (;;) {
    j = (j + 1) & index_mask_;
    if (index_[j] == 0) break;
    const size_t home = static_cast<size_t>(hashes_[index_[j] - 1]) & index_mask_;
    const bool movable = (i <= j) ? (home <= i || home > j) : (home <= i && home > j);
    if (movable) {
      index_[i] = index_[j];
      i = j;
    }
  }
  index_[i] = 0;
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
  potentials_[found] = 0.0f;
  index_[bucket] = found + 1;
  ++frames_in_use_;
  *slot = found;
  *is_new = true;
  return Status::Ok();
}

void Replay::release_frame(uint32_t slot) {
  if (--ref_counts_[slot] != 0) return;
  erase_from_index(slot);
  free_slots_[free_count_++] = slot;
  --frames_in_use_;
}

void Replay::add(uint32_t frame_slot, int32_t action, float reward, bool terminal,
                 uint32_t next_slot) {
  if (size_ == config_.capacity) {
    release_frame(frame_index_[head_]);
    release_frame(next_frame_index_[head_]);
  } else {
    ++size_;
  }
  ++ref_counts_[frame_slot];
  ++ref_counts_[next_slot];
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
  for (int b = 0; b < batch; ++b) {
    // Capacities above 2^32 are rejected by validate(), so one 32-bit draw covers the range.
    const int64_t i = rng.uniform_below(static_cast<uint32_t>(size_));
    const uint32_t s = frame_index_[i];
    const uint32_t s_next = next_frame_index_[i];
    out->frames[b] = frame(s);
    out->next_frames[b] = frame(s_next);
    out->frame_slots[b] = s;
    out->next_frame_slots[b] = s_next;
    out->actions[b] = actions_[i];
    out->rewards[b] = rewards_[i];
    out->terminals[b] = terminals_[i];
    out->potentials[b] = potentials_[s];
    out->next_potentials[b] = potentials_[s_next];
  }
  return Status::Ok();
}

Replay::View Replay::view() const {
  return View{size_,          head_,        config_.frame_capacity,
              frames_in_use_, frame_index_, next_frame_index_,
              actions_,       rewards_,     terminals_,
              frames_,        ref_counts_,  potentials_};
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
    insert_into_index(static_cast<uint32_t>(slot));
    ++frames_in_use_;
  }
  // Every transition must point at a live slot, or the file lied about its references.
  for (int64_t i = 0; i < size_; ++i) {
    const uint32_t a = frame_index_[i];
    const uint32_t b = next_frame_index_[i];
    if (a >= static_cast<uint32_t>(config_.frame_capacity) ||
        b >= static_cast<uint32_t>(config_.frame_capacity) || ref_counts_[a] == 0 ||
        ref_counts_[b] == 0 || actions_[i] > 15) {
      return Status::Error(StatusCode::kDataLoss,
                           "replay: transition %lld refers to a missing frame or action",
                           static_cast<long long>(i));
    }
  }
  return Status::Ok();
}

}  // namespace rls::models
