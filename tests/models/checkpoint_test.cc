#include "models/checkpoint.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "models/protocol.h"
#include "runtime/crc32.h"
#include "tests/models/agent_harness.h"

namespace rls::models {
namespace {

// Forwards to the grid and raises the stop flag after a given number of steps, the way SIGINT
// would in the middle of an epoch.
class StoppingGrid final : public Environment {
 public:
  StoppingGrid(GridNav& grid, int64_t stop_after, volatile int* stop)
      : grid_(grid), stop_after_(stop_after), stop_(stop) {}
  int action_count() const override { return grid_.action_count(); }
  void reset() override { grid_.reset(); }
  StepResult step(int action) override {
    if (++steps_ == stop_after_) *stop_ = 1;
    return grid_.step(action);
  }
  void observe(uint8_t* frame) const override { grid_.observe(frame); }
  int32_t state_id() const override { return grid_.state_id(); }
  int64_t save_state() const override { return grid_.save_state(); }
  Status restore_state(int64_t state) override { return grid_.restore_state(state); }

 private:
  GridNav& grid_;
  int64_t stop_after_;
  volatile int* stop_;
  int64_t steps_ = 0;
};

class VectorSink final : public ByteSink {
 public:
  Status write(const void* data, size_t bytes) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    return Status::Ok();
  }
  std::vector<uint8_t> bytes_;
};

const CheckpointField kTask[] = {{"grid_size", 5}, {"steps_per_epoch", 300}};

ProtocolConfig protocol() {
  ProtocolConfig config;
  config.steps_per_epoch = 300;
  return config;
}

struct RunOutcome {
  uint32_t crc = 0;
  std::vector<int64_t> scores;
  std::vector<float> losses;
  int64_t target_updates = 0;
};

RunOutcome run_straight(int epochs) {
  AgentHarness h(5, small_agent_config(5));
  EXPECT_TRUE(h.status.ok());
  EXPECT_TRUE(h.train_potential().ok());
  ProtocolState state;
  RunOutcome outcome;
  for (int e = 0; e < epochs; ++e) {
    EpochResult result;
    EXPECT_TRUE(run_epoch(*h.agent, h.grid, protocol(), state, nullptr, &result).ok());
    outcome.scores.push_back(result.score);
    outcome.losses.push_back(result.mean_loss);
    outcome.target_updates = result.target_updates;
  }
  outcome.crc = h.weights_crc();
  return outcome;
}

TEST(Checkpoint, ResumedMidEpochEndsLikeAnUninterruptedRun) {
  const int kEpochs = 3;
  const RunOutcome straight = run_straight(kEpochs);

  // Epoch 1 whole, then stopped 130 steps into epoch 2 and saved.
  std::vector<uint8_t> saved;
  RunOutcome resumed;
  {
    AgentHarness h(5, small_agent_config(5));
    ASSERT_TRUE(h.status.ok());
    ASSERT_TRUE(h.train_potential().ok());
    ProtocolState state;
    EpochResult result;
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, protocol(), state, nullptr, &result).ok());
    resumed.scores.push_back(result.score);
    resumed.losses.push_back(result.mean_loss);
    volatile int stop = 0;
    StoppingGrid stopping(h.grid, 130, &stop);
    ASSERT_TRUE(run_epoch(*h.agent, stopping, protocol(), state, &stop, &result).ok());
    ASSERT_TRUE(result.interrupted);
    EXPECT_EQ(state.step_in_epoch, 130);
    VectorSink sink;
    ASSERT_TRUE(save_checkpoint(*h.agent, state, kTask, 2, sink).ok());
    saved = sink.bytes_;
  }
  AgentHarness h(5, small_agent_config(5));
  ASSERT_TRUE(h.status.ok());
  ProtocolState state;
  BufferSource source(saved.data(), saved.size());
  Status status = load_checkpoint(*h.agent, &state, kTask, 2, source);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(state.epoch, 1);
  EXPECT_EQ(state.step_in_epoch, 130);
  while (state.epoch < kEpochs) {
    EpochResult result;
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, protocol(), state, nullptr, &result).ok());
    resumed.scores.push_back(result.score);
    resumed.losses.push_back(result.mean_loss);
    resumed.target_updates = result.target_updates;
  }
  EXPECT_EQ(h.weights_crc(), straight.crc);
  EXPECT_EQ(resumed.scores, straight.scores);
  EXPECT_EQ(resumed.losses, straight.losses);
  EXPECT_EQ(resumed.target_updates, straight.target_updates);
}

class CheckpointFile : public ::testing::Test {
 protected:
  void SetUp() override {
    harness_ = std::make_unique<AgentHarness>(5, small_agent_config(5));
    ASSERT_TRUE(harness_->status.ok());
    ASSERT_TRUE(harness_->train_potential().ok());
    ProtocolState state;
    ProtocolConfig config = protocol();
    config.steps_per_epoch = 120;
    EpochResult result;
    ASSERT_TRUE(run_epoch(*harness_->agent, harness_->grid, config, state, nullptr, &result).ok());
    VectorSink sink;
    ASSERT_TRUE(save_checkpoint(*harness_->agent, state, kTask, 2, sink).ok());
    bytes_ = sink.bytes_;
  }
  Status load(const std::vector<uint8_t>& bytes, const CheckpointField* task = kTask) {
    ProtocolState state;
    BufferSource source(bytes.data(), bytes.size());
    return load_checkpoint(*harness_->agent, &state, task, 2, source);
  }
  std::unique_ptr<AgentHarness> harness_;
  std::vector<uint8_t> bytes_;
};

TEST_F(CheckpointFile, RoundTripLoads) {
  EXPECT_TRUE(load(bytes_).ok());
}

TEST_F(CheckpointFile, FlippedPayloadByteFailsTheCrc) {
  // Bytes inside Q's weights: only the CRC can notice.
  std::vector<uint8_t> bad = bytes_;
  bad[bad.size() / 3] ^= 0x40;
  Status status = load(bad);
  EXPECT_EQ(status.code(), StatusCode::kDataLoss);
  EXPECT_NE(std::string(status.message()).find("CRC32"), std::string::npos) << status.message();
}

TEST_F(CheckpointFile, EveryTruncationIsRejected) {
  // Every length would take minutes with a 20 MB file; cut at a spread of points instead,
  // including inside the header and the trailer.
  for (size_t length : {size_t{0}, size_t{4}, size_t{15}, size_t{16}, size_t{100},
                        bytes_.size() / 2, bytes_.size() - 20, bytes_.size() - 1}) {
    std::vector<uint8_t> cut(bytes_.begin(), bytes_.begin() + static_cast<long>(length));
    EXPECT_FALSE(load(cut).ok()) << "length " << length;
  }
}

TEST_F(CheckpointFile, BadMagicAndVersionAreNamed) {
  std::vector<uint8_t> bad = bytes_;
  bad[0] = 'X';
  EXPECT_NE(std::string(load(bad).message()).find("magic"), std::string::npos);
  bad = bytes_;
  bad[8] = 99;
  EXPECT_NE(std::string(load(bad).message()).find("version 99"), std::string::npos);
}

TEST_F(CheckpointFile, ADifferentConfigurationIsNamed) {
  const CheckpointField other[] = {{"grid_size", 15}, {"steps_per_epoch", 300}};
  Status status = load(bytes_, other);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(status.message()).find("grid_size is 5 in the file but 15"),
            std::string::npos)
      << status.message();
}

// A forged checkpoint with its CRC32 made right, as the checkpoint fuzz target's build (which
// skips the comparison) sees every input: the payload runs from byte 16 to the 20-byte trailer.
std::vector<uint8_t> with_right_crc(std::vector<uint8_t> bytes) {
  const uint32_t crc = crc32(bytes.data() + 16, bytes.size() - 36);
  std::memcpy(bytes.data() + bytes.size() - 20, &crc, sizeof(crc));
  return bytes;
}

bool refused_with(const Status& status, const char* needle) {
  return !status.ok() && std::string(status.message()).find(needle) != std::string::npos;
}

// Caught by the checkpoint fuzz target's round trip (a load, then a save, must give the bytes
// read): the reserved header word is outside the CRC and was never checked, so damage there went
// unseen.
TEST_F(CheckpointFile, RefusesANonZeroReservedWord) {
  std::vector<uint8_t> bad = bytes_;
  bad[12] = 1;
  EXPECT_TRUE(refused_with(load(bad), "reserved word 00000001")) << load(bad).message();
}

// Caught by the checkpoint fuzz target's round trip: each of these was loaded although no save
// writes it: bytes after a field name's NUL, -0 for a field of 0, and an even
// random-stream increment (which Rng::restore made odd).
TEST_F(CheckpointFile, RefusesFieldsAndStreamsNoSaveWrites) {
  constexpr size_t kFields = 20;  // after magic, version, reserved and the field count
  constexpr size_t kFieldBytes = 40;
  // Field 18 is init_q_from_p, 0 in this run.
  const size_t init_q_from_p = kFields + 18 * kFieldBytes;
  ASSERT_EQ(std::string(reinterpret_cast<const char*>(&bytes_[init_q_from_p])), "init_q_from_p");
  std::vector<uint8_t> bad = bytes_;
  bad[init_q_from_p + 30] = 'x';
  EXPECT_TRUE(refused_with(load(with_right_crc(bad)), "field 18 is 'init_q_from_p'"));
  bad = bytes_;
  const double minus_zero = -0.0;
  std::memcpy(&bad[init_q_from_p + 32], &minus_zero, sizeof(minus_zero));
  EXPECT_TRUE(refused_with(load(with_right_crc(bad)), "init_q_from_p is -0"));
  // The streams: after the fields, 10 counters, the loss sum, the P flag and the current slot.
  uint32_t field_count = 0;
  std::memcpy(&field_count, &bytes_[16], sizeof(field_count));
  const size_t streams = kFields + field_count * kFieldBytes + 80 + 8 + 4 + 4;
  for (int stream = 0; stream < Agent::kStreamCount; ++stream) {
    bad = bytes_;
    const size_t increment = streams + 16 * static_cast<size_t>(stream) + 8;
    ASSERT_EQ(bad[increment] & 1, 1);
    bad[increment] ^= 1;
    EXPECT_TRUE(refused_with(load(with_right_crc(bad)), "has an even increment")) << stream;
  }
  EXPECT_TRUE(load(with_right_crc(bytes_)).ok());
}

// Caught by the checkpoint fuzz target's checks of the agent it loaded: an action the agent does
// not have (up to 15 was taken; Q has 4 outputs here), and frame slots whose reference counts are
// not the references the transitions and the current frame make.
TEST_F(CheckpointFile, RefusesTransitionsTheAgentCannotHave) {
  const Replay::View view = harness_->agent->replay().view();
  const size_t n = static_cast<size_t>(view.size);
  const size_t frames = static_cast<size_t>(view.frame_capacity);
  size_t live = 0;
  size_t shared_slot = frames;  // a slot with two references or more
  for (size_t slot = 0; slot < frames; ++slot) {
    live += view.ref_counts[slot] != 0 ? 1 : 0;
    if (shared_slot == frames && view.ref_counts[slot] >= 2) shared_slot = slot;
  }
  ASSERT_GT(n, 0u);
  ASSERT_LT(shared_slot, frames);
  // Read now: every load below overwrites the agent's arrays with the file's.
  const uint32_t shared_count = view.ref_counts[shared_slot];
  // The replay is the file's tail: size, head, the transition arrays, the slot arrays, the live
  // frames, then the trailer.
  const size_t tail = 16 + n * (4 + 4 + 1 + 4 + 1) + frames * (4 + 4) + live * kFrameBytes + 20;
  const size_t actions = bytes_.size() - tail + 16 + n * 8;
  const size_t ref_counts = actions + n * (1 + 4 + 1);
  std::vector<uint8_t> bad = bytes_;
  ASSERT_LT(bad[actions], 4);
  bad[actions] = 4;
  EXPECT_TRUE(refused_with(load(with_right_crc(bad)), "transition 0 has action 4"))
      << load(with_right_crc(bad)).message();
  for (const int change : {+1, -1}) {
    bad = bytes_;
    uint32_t count = 0;
    std::memcpy(&count, &bad[ref_counts + 4 * shared_slot], sizeof(count));
    ASSERT_EQ(count, shared_count);
    count += static_cast<uint32_t>(change);
    std::memcpy(&bad[ref_counts + 4 * shared_slot], &count, sizeof(count));
    EXPECT_TRUE(refused_with(load(with_right_crc(bad)), "references"))
        << change << ": " << load(with_right_crc(bad)).message();
  }
  EXPECT_TRUE(load(with_right_crc(bytes_)).ok());
}

}  // namespace
}  // namespace rls::models
