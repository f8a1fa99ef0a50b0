// libFuzzer target for load_checkpoint, into the small agent of checkpoint_fuzz_agent.h (built
// at the first input). An input is a checkpoint without its float blocks (networks and
// optimiser state, which the loader copies unchecked): they are read as zeros at the offset a
// real save puts them. What the loader accepts must leave a consistent agent (every transition
// on a live frame slot and an action the agent has, the current slot live, the scores possible,
// each frame slot counted once per reference) whose save gives back the bytes it read, the CRC
// aside when the fuzz build does not check it.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "models/checkpoint.h"
#include "models/replay.h"
#include "runtime/byte_stream.h"
#include "tests/fuzz/checkpoint_fuzz_agent.h"

namespace {

void require(bool condition) {
  if (!condition) __builtin_trap();
}

// The input with bulk_bytes of zeros inserted at bulk_offset (when the input reaches it).
class SplicedSource final : public rls::ByteSource {
 public:
  SplicedSource(const uint8_t* data, size_t size, uint64_t bulk_offset, uint64_t bulk_bytes)
      : data_(data),
        size_(size),
        bulk_offset_(bulk_offset),
        bulk_bytes_(size >= bulk_offset ? bulk_bytes : 0) {}
  rls::Status read(void* out, size_t bytes) override {
    if (bytes > size_ + bulk_bytes_ - position_) {
      return rls::Status::Error(rls::StatusCode::kDataLoss, "fuzz source: truncated");
    }
    uint8_t* to = static_cast<uint8_t*>(out);
    while (bytes > 0) {
      size_t n = 0;
      if (position_ < bulk_offset_) {
        n = std::min<uint64_t>(bytes, bulk_offset_ - position_);
        std::memcpy(to, data_ + position_, n);
      } else if (position_ < bulk_offset_ + bulk_bytes_) {
        n = std::min<uint64_t>(bytes, bulk_offset_ + bulk_bytes_ - position_);
        std::memset(to, 0, n);
      } else {
        n = bytes;
        std::memcpy(to, data_ + (position_ - bulk_bytes_), n);
      }
      to += n;
      bytes -= n;
      position_ += n;
    }
    return rls::Status::Ok();
  }
  // Input bytes read so far (the zeros not counted).
  size_t input_read() const {
    if (position_ <= bulk_offset_) return position_;
    if (position_ <= bulk_offset_ + bulk_bytes_) return bulk_offset_;
    return position_ - bulk_bytes_;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  uint64_t bulk_offset_;
  uint64_t bulk_bytes_;
  uint64_t position_ = 0;
};

// A save with the float blocks left out (they are the zeros that were read); a write that
// straddles their edges must hold zeros inside them.
class SkippingSink final : public rls::ByteSink {
 public:
  SkippingSink(uint64_t bulk_offset, uint64_t bulk_bytes)
      : bulk_offset_(bulk_offset), bulk_bytes_(bulk_bytes) {}
  rls::Status write(const void* data, size_t bytes) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    if (position_ >= bulk_offset_ && position_ + bytes <= bulk_offset_ + bulk_bytes_) {
      position_ += bytes;  // one of the float blocks: the zeros that were read
      return rls::Status::Ok();
    }
    for (size_t i = 0; i < bytes; ++i, ++position_) {
      if (position_ >= bulk_offset_ && position_ < bulk_offset_ + bulk_bytes_) {
        require(p[i] == 0);
      } else {
        bytes_.push_back(p[i]);
      }
    }
    return rls::Status::Ok();
  }
  std::vector<uint8_t> bytes_;

 private:
  uint64_t bulk_offset_;
  uint64_t bulk_bytes_;
  uint64_t position_ = 0;
};

void check_agent(const rls::models::Agent& agent, const rls::models::ProtocolState& protocol) {
  const rls::models::Replay::View v = agent.replay().view();
  require(v.size >= 0 && v.size <= agent.replay().capacity());
  for (int64_t i = 0; i < v.size; ++i) {
    require(v.frame_index[i] < static_cast<uint32_t>(v.frame_capacity) &&
            v.next_frame_index[i] < static_cast<uint32_t>(v.frame_capacity));
    require(v.ref_counts[v.frame_index[i]] > 0 && v.ref_counts[v.next_frame_index[i]] > 0);
    require(v.actions[i] < agent.config().actions);
  }
  // Each slot's count is its references: one per transition end, one for the agent's own frame.
  // A count too low frees a frame still in use when a transition is overwritten; too high keeps
  // a slot forever.
  std::vector<uint32_t> references(static_cast<size_t>(v.frame_capacity), 0);
  for (int64_t i = 0; i < v.size; ++i) {
    ++references[v.frame_index[i]];
    ++references[v.next_frame_index[i]];
  }
  const uint32_t slot = agent.current_slot();
  if (slot < references.size()) ++references[slot];
  for (size_t s = 0; s < references.size(); ++s)
    require(v.ref_counts[s] == references[s]);
  require(slot == rls::models::Replay::kNoSlot ||
          (slot < static_cast<uint32_t>(v.frame_capacity) && v.ref_counts[slot] > 0));
  require(protocol.score >= 0 && protocol.score <= protocol.epoch);
  require(protocol.first_success_epoch >= -1 && protocol.first_success_epoch <= protocol.epoch);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static rls::fuzz::CheckpointRig* rig = new rls::fuzz::CheckpointRig();
  SplicedSource source(data, size, rig->bulk_offset, rig->bulk_bytes);
  rls::models::ProtocolState protocol;
  if (!rls::models::load_checkpoint(rig->agent, &protocol, rls::fuzz::kCheckpointTaskFields,
                                    rls::fuzz::kCheckpointTaskFieldCount, source)
           .ok()) {
    return 0;
  }
  require(size >= rig->bulk_offset);
  check_agent(rig->agent, protocol);

  SkippingSink saved(rig->bulk_offset, rig->bulk_bytes);
  require(rls::models::save_checkpoint(rig->agent, protocol, rls::fuzz::kCheckpointTaskFields,
                                       rls::fuzz::kCheckpointTaskFieldCount, saved)
              .ok());
  const size_t read = source.input_read();
  require(saved.bytes_.size() == read);
  // The trailer: CRC32 (4 B), payload size (8 B), end magic (8 B).
  const size_t crc_at = read - 20;
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  std::memcpy(saved.bytes_.data() + crc_at, data + crc_at, 4);
#endif
  (void)crc_at;
  require(std::memcmp(saved.bytes_.data(), data, read) == 0);
  return 0;
}
