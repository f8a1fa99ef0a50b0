// The A3C learner: its bind against its plan, its bounds, one learner run in turn equal to A2C
// with one actor bit for bit, two learners in turn equal to a naive reference (shaped returns
// across terminals and rollout ends, the shared parameters and RMSProp statistics), its
// checkpoint, and threaded learners with no heap after startup and their lock counts.
#include "models/a3c.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "kernels/kernel_path.h"
#include "models/a2c_checkpoint.h"
#include "models/a3c_checkpoint.h"
#include "models/a3c_protocol.h"
#include "runtime/crc32.h"
#include "runtime/host/heap_guard.h"
#include "tests/bind_matches_plan.h"
#include "tests/models/a2c_harness.h"

namespace rls::models {
namespace {

A2cConfig small_config(int learners, bool shaping) {
  A2cConfig config;
  config.actors = learners;
  config.rollout = 5;
  config.shaping = shaping;
  config.potential.epochs = 3;
  return config;
}

class VectorSink final : public ByteSink {
 public:
  Status write(const void* data, size_t count) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + count);
    return Status::Ok();
  }
  std::vector<uint8_t> bytes;
};

const CheckpointField kTask[] = {{"grid_size", 5}};

// An A3C learner on the 5x5 grid, one grid per learner and one for the tests.
class A3cHarness {
 public:
  explicit A3cHarness(A2cConfig config) : config_(config) {
    for (GridNav& grid : grids_)
      EXPECT_TRUE(GridNav::create(GridConfig::paper(5), &grid).ok());
    config_.actions = grids_[0].action_count();
    if (config_.shaping) {
      config_.max_demonstrations = static_cast<int32_t>(demonstration_pair_count(grids_[0], 5));
    }
    A3c::plan(config_, plan);
    EXPECT_TRUE(plan.status().ok()) << plan.status().message();
    region_.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    arena = Arena(region_.get(), plan.total_bytes());
    learner = std::make_unique<A3c>();
    status = learner->bind(config_, arena);
    Environment* envs[kMaxA3cLearners];
    for (int i = 0; i < config_.actors; ++i)
      envs[i] = &grids_[i + 1];
    if (status.ok()) status = learner->initialise(envs, grids_[0]);
  }

  Status train_potential() {
    int32_t count = 0;
    RLS_RETURN_IF_ERROR(collect_demonstrations(grids_[0], 5, learner->demonstration_frames(),
                                               learner->demonstration_actions(),
                                               config_.max_demonstrations, &count));
    PotentialReport report;
    return learner->train_potential(count, &report);
  }

  Plan plan;
  Arena arena;
  std::unique_ptr<A3c> learner;
  Status status;

 private:
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  A2cConfig config_;
  GridNav grids_[5];
  std::unique_ptr<uint8_t, Free> region_;
};

TEST(A3c, BindCarvesItsPlan) {
  for (bool shaping : {false, true}) {
    A2cConfig config = small_config(3, shaping);
    config.history = shaping ? 2 : 1;
    config.max_demonstrations = 40;
    Plan plan;
    A3c::plan(config, plan);
    auto learner = std::make_unique<A3c>();
    test_util::expect_bind_carves_plan(plan,
                                       [&](Arena& arena) { return learner->bind(config, arena); });
    // Each learner's block holds its own sub-plan exactly.
    Plan sub;
    A3c::plan_learner(config, sub);
    EXPECT_EQ(A3c::learner_bytes(config), (sub.total_bytes() + 63) / 64 * 64);
  }
}

TEST(A3c, RefusesBadConfigurations) {
  A2cConfig config = small_config(0, false);
  EXPECT_FALSE(A3c::validate(config).ok());
  config = small_config(kMaxA3cLearners + 1, false);
  EXPECT_FALSE(A3c::validate(config).ok());
  config = small_config(kMaxA3cLearners, false);
  EXPECT_TRUE(A3c::validate(config).ok());
  config.optimizer.kind = OptimizerKind::kAdam;
  EXPECT_FALSE(A3c::validate(config).ok());
}

TEST(A3c, LearnersMustHaveTheirOwnEnvironments) {
  A2cConfig config = small_config(2, false);
  GridNav grid;
  ASSERT_TRUE(GridNav::create(GridConfig::paper(5), &grid).ok());
  config.actions = grid.action_count();
  Plan plan;
  A3c::plan(config, plan);
  std::unique_ptr<void, decltype(&std::free)> region(
      std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64), &std::free);
  Arena arena(region.get(), plan.total_bytes());
  auto learner = std::make_unique<A3c>();
  ASSERT_TRUE(learner->bind(config, arena).ok());
  Environment* envs[2] = {&grid, &grid};
  EXPECT_FALSE(learner->initialise(envs, grid).ok());
}

// One learner in turn takes A2C's steps with one actor: the same streams, forwards, returns and
// optimiser step (applied layer by layer, which is elementwise and so the same bits).
TEST(A3c, OneLearnerInTurnIsA2cWithOneActor) {
  for (bool shaping : {false, true}) {
    A3cHarness a3c(small_config(1, shaping));
    ASSERT_TRUE(a3c.status.ok()) << a3c.status.message();
    A2cHarness a2c(5, small_config(1, shaping));
    ASSERT_TRUE(a2c.status.ok()) << a2c.status.message();
    if (shaping) {
      ASSERT_TRUE(a3c.train_potential().ok());
      ASSERT_TRUE(a2c.train_potential().ok());
    }
    bool interrupted = false;
    // 120 steps: 24 updates, and episodes end on the way (checked), so the terminal path runs.
    ASSERT_TRUE(a3c.learner->train_until(120, nullptr, &interrupted).ok());
    EXPECT_FALSE(interrupted);
    for (int step = 0; step < 120; ++step)
      ASSERT_TRUE(a2c.learner->step(a2c.grid).ok());
    const A2cCounters& c3 = a3c.learner->counters();
    const A2cCounters& c2 = a2c.learner->counters();
    EXPECT_EQ(c3.env_steps, 120);
    EXPECT_GT(c2.episodes, 0) << "shaping " << shaping;
    EXPECT_EQ(c3.updates, c2.updates);
    EXPECT_EQ(c3.episodes, c2.episodes);
    EXPECT_EQ(c3.policy_loss, c2.policy_loss);
    const size_t count = a2c.learner->net().parameter_count();
    EXPECT_EQ(0, std::memcmp(a3c.learner->shared_net().parameters(),
                             a2c.learner->net().parameters(), count * sizeof(float)))
        << "shaping " << shaping;
    EXPECT_EQ(0, std::memcmp(a3c.learner->optimizer().state(), a2c.learner->optimizer().state(),
                             a2c.learner->optimizer().state_count() * sizeof(float)));
    EXPECT_EQ(a3c.learner->optimizer().step_count(), a2c.learner->optimizer().step_count());
  }
}

// Learners in turn are deterministic, so there a checkpoint's load continues bit for bit: what
// the sections hold is the whole state between rollouts.
TEST(A3c, CheckpointHoldsTheStateBetweenRollouts) {
  A3cHarness straight(small_config(2, true));
  A3cHarness resumed(small_config(2, true));
  ASSERT_TRUE(straight.status.ok() && resumed.status.ok());
  ASSERT_TRUE(straight.train_potential().ok());
  bool interrupted = false;
  ASSERT_TRUE(straight.learner->train_until(50, nullptr, &interrupted).ok());
  A2cProtocolState state;
  state.epoch = 1;
  VectorSink sink;
  ASSERT_TRUE(save_a3c_checkpoint(*straight.learner, state, kTask, 1, sink).ok());
  BufferSource source(sink.bytes.data(), sink.bytes.size());
  A2cProtocolState loaded;
  const Status status = load_a3c_checkpoint(*resumed.learner, &loaded, kTask, 1, source);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(loaded.epoch, 1);
  EXPECT_EQ(resumed.learner->counters().env_steps, straight.learner->counters().env_steps);
  ASSERT_TRUE(straight.learner->train_until(100, nullptr, &interrupted).ok());
  ASSERT_TRUE(resumed.learner->train_until(100, nullptr, &interrupted).ok());
  const size_t count = straight.learner->shared_net().parameter_count();
  EXPECT_EQ(0, std::memcmp(straight.learner->shared_net().parameters(),
                           resumed.learner->shared_net().parameters(), count * sizeof(float)));
  // A changed learner count is refused by name, and so is another algorithm's file.
  A3cHarness three(small_config(3, true));
  BufferSource again(sink.bytes.data(), sink.bytes.size());
  const Status refused = load_a3c_checkpoint(*three.learner, &loaded, kTask, 1, again);
  EXPECT_NE(std::string(refused.message()).find("actors is 2 in the file but 3"), std::string::npos)
      << refused.message();
  A2cHarness a2c(5, small_config(2, true));
  VectorSink a2c_sink;
  ASSERT_TRUE(save_a2c_checkpoint(*a2c.learner, state, kTask, 1, a2c_sink).ok());
  BufferSource other(a2c_sink.bytes.data(), a2c_sink.bytes.size());
  const Status magic = load_a3c_checkpoint(*resumed.learner, &loaded, kTask, 1, other);
  EXPECT_NE(std::string(magic.message()).find("not an a3c checkpoint"), std::string::npos)
      << magic.message();
}

// Export and eval read an A3C checkpoint without binding its learners: the shared parameters and
// P come out as the learner held them, P's training is reported, and the file's checks stay.
TEST(A3c, CheckpointNetworksReadWithoutTheLearners) {
  A3cHarness harness(small_config(2, true));
  ASSERT_TRUE(harness.status.ok());
  ASSERT_TRUE(harness.train_potential().ok());
  bool interrupted = false;
  ASSERT_TRUE(harness.learner->train_until(100, nullptr, &interrupted).ok());
  A2cProtocolState state;
  state.epoch = 1;
  VectorSink sink;
  ASSERT_TRUE(save_a3c_checkpoint(*harness.learner, state, kTask, 1, sink).ok());
  const A2cConfig& config = harness.learner->config();
  const Network& shared_net = harness.learner->shared_net();
  const Network& p_net = harness.learner->p();
  ASSERT_EQ(shared_net.parameter_count(),
            Network::parameter_count(config.actions + 1, config.history));
  std::vector<float> shared(shared_net.parameter_count());
  std::vector<float> p(p_net.parameter_count());
  bool trained = false;
  BufferSource source(sink.bytes.data(), sink.bytes.size());
  Status status = read_a3c_networks(config, kTask, 1, source, shared.data(), p.data(), &trained);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(trained);
  EXPECT_EQ(0, std::memcmp(shared.data(), shared_net.parameters(), shared.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(p.data(), p_net.parameters(), p.size() * sizeof(float)));

  // One byte of the parameters changed: the CRC refuses it.
  std::vector<uint8_t> bad = sink.bytes;
  bad[bad.size() / 2] ^= 0x40;
  BufferSource corrupt(bad.data(), bad.size());
  status = read_a3c_networks(config, kTask, 1, corrupt, shared.data(), p.data(), &trained);
  EXPECT_NE(std::string(status.message()).find("CRC32"), std::string::npos) << status.message();
  // Another learner count, another task and another algorithm's file are refused by name.
  A2cConfig three = config;
  three.actors = 3;
  BufferSource again(sink.bytes.data(), sink.bytes.size());
  status = read_a3c_networks(three, kTask, 1, again, shared.data(), p.data(), &trained);
  EXPECT_NE(std::string(status.message()).find("actors is 2 in the file but 3"), std::string::npos)
      << status.message();
  const CheckpointField other_task[] = {{"grid_size", 7}};
  BufferSource task(sink.bytes.data(), sink.bytes.size());
  status = read_a3c_networks(config, other_task, 1, task, shared.data(), p.data(), &trained);
  EXPECT_NE(std::string(status.message()).find("grid_size is 5 in the file but 7"),
            std::string::npos)
      << status.message();
  A2cHarness a2c(5, small_config(2, true));
  VectorSink a2c_sink;
  ASSERT_TRUE(save_a2c_checkpoint(*a2c.learner, state, kTask, 1, a2c_sink).ok());
  BufferSource a2c_file(a2c_sink.bytes.data(), a2c_sink.bytes.size());
  status = read_a3c_networks(config, kTask, 1, a2c_file, shared.data(), p.data(), &trained);
  EXPECT_NE(std::string(status.message()).find("not an a3c checkpoint"), std::string::npos)
      << status.message();

  // Without shaping there is no P to read, and none was trained.
  A3cHarness plain(small_config(2, false));
  ASSERT_TRUE(plain.status.ok());
  ASSERT_TRUE(plain.learner->train_until(100, nullptr, &interrupted).ok());
  VectorSink plain_sink;
  ASSERT_TRUE(save_a3c_checkpoint(*plain.learner, state, kTask, 1, plain_sink).ok());
  BufferSource plain_file(plain_sink.bytes.data(), plain_sink.bytes.size());
  status = read_a3c_networks(plain.learner->config(), kTask, 1, plain_file, shared.data(), nullptr,
                             &trained);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_FALSE(trained);
  EXPECT_EQ(0, std::memcmp(shared.data(), plain.learner->shared_net().parameters(),
                           shared.size() * sizeof(float)));
}

// A task whose episodes end on a schedule, for the returns across terminals: `length` cells in a
// row, numbered from `first` and drawn as the grid draws its cells; every action moves one cell
// on, the last cell ends the episode with +1, and each other step pays (action - 1.5) / 4, so the
// rewards depend on the sampled actions.
class Chain final : public Environment {
 public:
  Chain(int32_t length, int32_t first) : length_(length), first_(first) {}
  int action_count() const override { return 4; }
  void reset() override { cell_ = 0; }
  StepResult step(int action) override {
    ++cell_;
    if (cell_ == length_ - 1) return {1.0f, true};
    return {0.25f * static_cast<float>(action) - 0.375f, false};
  }
  void observe(uint8_t* frame) const override {
    render_cell_number(static_cast<uint32_t>(first_ + cell_), frame);
  }
  int32_t state_id() const override { return first_ + cell_; }
  int64_t save_state() const override { return cell_; }
  Status restore_state(int64_t state) override {
    cell_ = static_cast<int32_t>(state);
    return Status::Ok();
  }

 private:
  int32_t length_;
  int32_t first_;
  int32_t cell_ = 0;
};

// A3C's learners in turn, written out naively: one network, one optimiser and one copy of each
// learner's task and stream, every rollout stepped, shaped, returned and applied in the order the
// learners take their turns. P's values come from frames this reference observes itself.
class NaiveA3c {
 public:
  NaiveA3c(const A2cConfig& config, const Network& shared, const Network& p) : config_(config) {
    const NetworkConfig net{config.rollout, config.actions + 1, true, config.history};
    const NetworkConfig potential{1, config.actions, false, config.history};
    const size_t parameters = Network::parameter_count(config.actions + 1, config.history);
    Plan plan;
    Network::plan(net, "ref.ac", plan);
    Network::plan(potential, "ref.p", plan);
    Optimizer::plan(config.optimizer, parameters, "ref.optimizer", plan);
    region_.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    Arena arena(region_.get(), plan.total_bytes());
    status = net_.bind(net, "ref.ac", arena);
    if (status.ok()) status = p_.bind(potential, "ref.p", arena);
    if (status.ok()) status = optimizer_.bind(config.optimizer, parameters, "ref.optimizer", arena);
    if (status.ok()) status = net_.copy_parameters_from(shared);
    if (status.ok()) status = p_.copy_parameters_from(p);
    size_t scratch = Network::scratch_bytes(net);
    if (Network::scratch_bytes(potential) > scratch) scratch = Network::scratch_bytes(potential);
    scratch_.resize(scratch);
  }

  float max_p(const uint8_t* frame) {
    const uint8_t* frames[1] = {frame};
    float values[4];
    EXPECT_TRUE(p_.forward(frames, 1, values, scratch_.data(), scratch_.size()).ok());
    float best = values[0];
    for (int a = 1; a < 4; ++a)
      best = values[a] > best ? values[a] : best;
    return best;
  }

  // One learner's rollout and update from its task's current state; `terminals` gets the steps
  // that ended an episode.
  void rollout(Chain& env, Rng& stream, std::vector<int>* terminals) {
    const int steps = config_.rollout;
    const int width = config_.actions + 1;
    const float gamma = config_.gamma;
    std::vector<uint8_t> frames(static_cast<size_t>(steps + 1) * kFrameBytes);
    std::vector<int32_t> actions(static_cast<size_t>(steps));
    std::vector<float> shaped(static_cast<size_t>(steps));
    std::vector<uint8_t> ended(static_cast<size_t>(steps));
    std::vector<float> outputs(static_cast<size_t>(steps) * width);
    std::vector<float> grad(static_cast<size_t>(steps) * width);
    env.observe(frames.data());
    for (int t = 0; t < steps; ++t) {
      uint8_t* s = frames.data() + static_cast<size_t>(t) * kFrameBytes;
      uint8_t* next = s + kFrameBytes;
      const uint8_t* input[1] = {s};
      float out[5];
      EXPECT_TRUE(net_.forward(input, 1, out, scratch_.data(), scratch_.size()).ok());
      actions[t] = actor_critic::sample_action(out, config_.actions, stream);
      const StepResult result = env.step(actions[t]);
      // After a terminal the next state is the next episode's start.
      if (result.terminal) env.reset();
      env.observe(next);
      ended[t] = result.terminal ? 1 : 0;
      // r + F with F = gamma P(s') - P(s) summed first, as its definition reads: r + gamma P(s')
      // - P(s) from the left rounds differently, in the last bit on some kernel paths.
      const float f = gamma * max_p(next) - max_p(s);
      shaped[t] = result.terminal ? result.reward : result.reward + f;
      if (result.terminal) terminals->push_back(t);
    }
    const uint8_t* last[1] = {frames.data() + static_cast<size_t>(steps) * kFrameBytes};
    float out[5];
    EXPECT_TRUE(net_.forward(last, 1, out, scratch_.data(), scratch_.size()).ok());
    const float bootstrap = out[config_.actions];
    // The returns backwards, as the learner sums them ...
    std::vector<float> returns(static_cast<size_t>(steps));
    float next_return = bootstrap;
    for (int t = steps - 1; t >= 0; --t) {
      next_return = shaped[t] + (ended[t] != 0 ? 0.0f : gamma * next_return);
      returns[t] = next_return;
    }
    // ... and forwards from their definition: the shaped rewards up to the episode's end, then
    // gamma^(T - t) V(s_T) only where no terminal came between t and the rollout's end.
    for (int t = 0; t < steps; ++t) {
      double sum = 0.0, discount = 1.0;
      bool cut = false;
      for (int k = t; k < steps && !cut; ++k) {
        sum += discount * shaped[k];
        discount *= gamma;
        cut = ended[k] != 0;
      }
      if (!cut) sum += discount * bootstrap;
      EXPECT_NEAR(returns[t], sum, 1e-5) << "step " << t;
    }
    std::vector<const uint8_t*> batch(static_cast<size_t>(steps));
    for (int t = 0; t < steps; ++t)
      batch[t] = frames.data() + static_cast<size_t>(t) * kFrameBytes;
    EXPECT_TRUE(
        net_.forward(batch.data(), steps, outputs.data(), scratch_.data(), scratch_.size()).ok());
    actor_critic::LossStats stats;
    actor_critic::loss_gradient(outputs.data(), actions.data(), returns.data(), steps,
                                config_.actions, config_.loss, grad.data(), &stats);
    EXPECT_TRUE(net_.backward(grad.data(), scratch_.data(), scratch_.size()).ok());
    actor_critic::clip_gradient_norm(net_.gradients(), net_.parameter_count(),
                                     config_.max_grad_norm);
    EXPECT_TRUE(optimizer_.step(net_.parameters(), net_.gradients()).ok());
    last_stats = stats;
  }

  Network net_;
  Optimizer optimizer_;
  actor_critic::LossStats last_stats;  // the last rollout's
  Status status;

 private:
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  A2cConfig config_;
  Network p_;
  std::unique_ptr<uint8_t, Free> region_;
  std::vector<uint8_t> scratch_;
};

// Two learners in turn against the naive reference: learner 0's episodes last 2 steps (terminals
// inside a rollout and at its last step), learner 1's 3 (an episode carried across the rollouts'
// end, bootstrapped). Each learner's F must come from its own task's frames s and s', the returns
// must be cut at its terminals, and every update must start from the shared parameters the other
// learner's update left, with the one set of RMSProp statistics: bit for bit.
TEST(A3c, TwoLearnersInTurnMatchANaiveReference) {
  A2cConfig config = small_config(2, true);
  config.actions = 4;
  config.potential.batch = 8;
  config.max_demonstrations = 8;
  Chain tasks[3] = {Chain(3, 1), Chain(4, 10), Chain(3, 1)};  // learners 0 and 1, the tests
  Plan plan;
  A3c::plan(config, plan);
  std::unique_ptr<void, decltype(&std::free)> region(
      std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64), &std::free);
  Arena arena(region.get(), plan.total_bytes());
  auto learner = std::make_unique<A3c>();
  ASSERT_TRUE(learner->bind(config, arena).ok());
  Environment* envs[2] = {&tasks[0], &tasks[1]};
  ASSERT_TRUE(learner->initialise(envs, tasks[2]).ok());
  // P learns "the cell number modulo 4" on cells 1..8: its values differ from cell to cell.
  for (int32_t d = 0; d < 8; ++d) {
    render_cell_number(static_cast<uint32_t>(d + 1),
                       learner->demonstration_frames() + static_cast<size_t>(d) * kFrameBytes);
    learner->demonstration_actions()[d] = (d + 1) % 4;
  }
  PotentialReport report;
  ASSERT_TRUE(learner->train_potential(8, &report).ok());

  NaiveA3c reference(config, learner->shared_net(), learner->p());
  ASSERT_TRUE(reference.status.ok()) << reference.status.message();
  // Shaping has something to check: P tells the chains' cells apart.
  std::vector<uint8_t> frame(kFrameBytes), other(kFrameBytes);
  render_cell_number(1, frame.data());
  render_cell_number(2, other.data());
  EXPECT_GT(std::fabs(reference.max_p(frame.data()) - reference.max_p(other.data())), 1e-4f);
  render_cell_number(10, frame.data());
  render_cell_number(11, other.data());
  EXPECT_GT(std::fabs(reference.max_p(frame.data()) - reference.max_p(other.data())), 1e-4f);

  bool interrupted = false;
  // In turn: learner 0, 1, 0, 1, each a rollout of 5.
  ASSERT_TRUE(learner->train_until(20, nullptr, &interrupted).ok());
  Chain copies[2] = {Chain(3, 1), Chain(4, 10)};
  Rng streams[2];
  for (int i = 0; i < 2; ++i)
    streams[i].reseed(config.seed, 2 + (static_cast<uint64_t>(i) << 32));
  std::vector<int> terminals[2][2];
  double value_loss[2] = {0, 0}, policy_loss[2] = {0, 0};
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < 2; ++i) {
      reference.rollout(copies[i], streams[i], &terminals[i][round]);
      // Summed per learner in the learners' order, then over the learners, as their counters are.
      value_loss[i] += reference.last_stats.value_loss;
      policy_loss[i] += reference.last_stats.policy_loss;
    }
  }
  // The schedule the chains impose (steps 0..4 of each rollout).
  EXPECT_EQ(terminals[0][0], (std::vector<int>{1, 3}));
  EXPECT_EQ(terminals[0][1], (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(terminals[1][0], (std::vector<int>{2}));
  EXPECT_EQ(terminals[1][1], (std::vector<int>{0, 3}));

  const A2cCounters& counters = learner->counters();
  EXPECT_EQ(counters.env_steps, 20);
  EXPECT_EQ(counters.updates, 4);
  EXPECT_EQ(counters.episodes, 5 + 3);
  EXPECT_EQ(counters.value_loss, value_loss[0] + value_loss[1]);
  EXPECT_EQ(counters.policy_loss, policy_loss[0] + policy_loss[1]);
  const size_t count = learner->shared_net().parameter_count();
  EXPECT_EQ(0, std::memcmp(learner->shared_net().parameters(), reference.net_.parameters(),
                           count * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(learner->optimizer().state(), reference.optimizer_.state(),
                           reference.optimizer_.state_count() * sizeof(float)));
  EXPECT_EQ(learner->optimizer().step_count(), 4u);
}

TEST(A3c, ThreadedLearnersMakeNoHeapAllocationsAfterStartup) {
  A3cHarness h(small_config(3, true));
  ASSERT_TRUE(h.status.ok()) << h.status.message();
  ASSERT_TRUE(h.learner->start_threads().ok());
  const uint64_t before = heap_guard::allocation_count();
  ASSERT_TRUE(h.train_potential().ok());
  ProtocolConfig protocol;
  protocol.steps_per_epoch = 100;
  protocol.test_steps = 20;  // the tests' forwards are not what this checks
  A2cProtocolState state;
  A2cEpochResult result;
  for (int epoch = 0; epoch < 2; ++epoch)
    ASSERT_TRUE(run_a3c_epoch(*h.learner, protocol, state, nullptr, &result).ok());
  EXPECT_EQ(heap_guard::allocation_count(), before);
  EXPECT_EQ(h.arena.high_water(), h.plan.total_bytes());
  EXPECT_GE(result.env_steps, 200);
  // Each learner finishes the rollout it is in: at most one more each.
  EXPECT_LE(result.env_steps, 200 + 3 * 5);
  EXPECT_EQ(result.env_steps, result.updates * 5);
  // A snapshot and an update take each of the five layers' locks once.
  const A3cLockCost cost = h.learner->lock_cost();
  EXPECT_EQ(cost.acquisitions, result.updates * 2 * kLayerCount);
  EXPECT_LE(cost.contended, cost.acquisitions);
  EXPECT_GE(cost.wait_seconds, 0.0);
  EXPECT_GT(cost.busy_seconds, 0.0);
}

}  // namespace
}  // namespace rls::models
