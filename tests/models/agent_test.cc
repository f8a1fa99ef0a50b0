#include "models/agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "kernels/kernel_path.h"
#include "models/protocol.h"
#include "runtime/host/heap_guard.h"
#include "runtime/host/thread_pool.h"
#include "tests/models/agent_harness.h"

namespace rls::models {
namespace {

TEST(AdaptiveRule, HandComputedDecisions) {
  // Summed Huber 0.0004: sum rule 0.0004 <= 0.02 copies; the code's sqrt(0.0004) = 0.02 is not
  // < 0.02, so it does not.
  EXPECT_TRUE(adaptive_update_due(AdaptiveRule::kSum, 0.02f, 0.0004f, 0.0004f, 32));
  EXPECT_FALSE(adaptive_update_due(AdaptiveRule::kCode, 0.02f, 0.0004f, 0.0004f, 32));
  EXPECT_TRUE(adaptive_update_due(AdaptiveRule::kCode, 0.02f, 0.0003f, 0.0003f, 32));
  // Summed 0.5 fails sum, but its mean over 32 of (Q-y)^2/2, 0.5/32 = 0.0156, passes mean.
  EXPECT_FALSE(adaptive_update_due(AdaptiveRule::kSum, 0.02f, 0.5f, 0.5f, 32));
  EXPECT_TRUE(adaptive_update_due(AdaptiveRule::kMean, 0.02f, 0.5f, 0.5f, 32));
  EXPECT_FALSE(adaptive_update_due(AdaptiveRule::kMean, 0.02f, 0.7f, 0.7f, 32));
  EXPECT_TRUE(adaptive_update_due(AdaptiveRule::kSum, 0.02f, 0.02f, 0.02f, 32));  // <= is inclusive
}

TEST(Agent, EpsilonScheduleFollowsTheReference) {
  AgentConfig config = small_agent_config(5);
  config.shaping = false;
  config.replay_start = 500;
  config.epsilon_decay_steps = 100000;
  AgentHarness h(5, config);
  ASSERT_TRUE(h.status.ok()) << h.status.message();
  AgentCounters& counters = h.agent->counters();
  counters.env_steps = 0;
  EXPECT_FLOAT_EQ(h.agent->epsilon(), 1.0f);
  counters.env_steps = 499;
  EXPECT_FLOAT_EQ(h.agent->epsilon(), 1.0f);
  counters.env_steps = 500 + 50000;
  EXPECT_FLOAT_EQ(h.agent->epsilon(), 0.55f);
  counters.env_steps = 500 + 100000;
  EXPECT_FLOAT_EQ(h.agent->epsilon(), 0.1f);
  counters.env_steps = 10000000;
  EXPECT_FLOAT_EQ(h.agent->epsilon(), 0.1f);
}

TEST(Agent, PlanEqualsHighWaterAndShapingOffPlansNoP) {
  AgentConfig config = small_agent_config(5);
  AgentHarness with_p(5, config);
  ASSERT_TRUE(with_p.status.ok()) << with_p.status.message();
  EXPECT_EQ(with_p.arena.high_water(), with_p.plan.total_bytes());
  config.shaping = false;
  AgentHarness without_p(5, config);
  ASSERT_TRUE(without_p.status.ok());
  EXPECT_EQ(without_p.arena.high_water(), without_p.plan.total_bytes());
  // P's parameters and gradients are planned with shaping only; laid end to end they cost both,
  // and in the phased plan (P's gradients under the learning's blocks) its parameters still do.
  const size_t p_parameter_bytes = Network::parameter_count(4, 1) * sizeof(float);
  EXPECT_LT(without_p.plan.unphased_bytes(), with_p.plan.unphased_bytes() - 2 * p_parameter_bytes);
  EXPECT_LT(without_p.plan.total_bytes(), with_p.plan.total_bytes() - p_parameter_bytes);
  for (int i = 0; i < without_p.plan.block_count(); ++i) {
    EXPECT_NE(std::strncmp(without_p.plan.block(i).name, "p.", 2), 0)
        << without_p.plan.block(i).name;
    EXPECT_NE(std::strncmp(without_p.plan.block(i).name, "p_train.", 8), 0)
        << without_p.plan.block(i).name;
  }
}

TEST(Agent, ShapingWithoutATrainedPIsRefused) {
  AgentHarness h(5, small_agent_config(5));
  ASSERT_TRUE(h.status.ok());
  bool ended = false;
  EXPECT_EQ(h.agent->train_step(h.grid, false, &ended).code(), StatusCode::kFailedPrecondition);
}

// The TD target of one stored transition, recomputed here from the networks' own outputs:
// y = r (terminal) or r + gamma max Q'(s') + gamma max P(s') - max P(s).
void check_single_transition_target(bool shaping, bool terminal) {
  AgentConfig config = small_agent_config(5);
  config.batch = 1;
  config.shaping = shaping;
  config.replay_start = 1;
  config.target_update = TargetUpdate::kStatic;
  config.target_period = 1000000;
  AgentHarness h(5, config);
  ASSERT_TRUE(h.status.ok()) << h.status.message();
  if (shaping) {
    ASSERT_TRUE(h.train_potential().ok());
  }
  Agent& agent = *h.agent;
  // Make Q' differ from Q so the test sees which network the bootstrap uses.
  for (size_t i = 0; i < agent.q_target().parameter_count(); i += 7) {
    agent.q_target().parameters()[i] *= 1.5f;
  }
  std::vector<uint8_t> s(kFrameBytes), s_next(kFrameBytes);
  h.grid.reset();
  h.grid.observe(s.data());
  const StepResult step = h.grid.step(kActionRight);
  h.grid.observe(s_next.data());
  ASSERT_EQ(step.reward, 0.0f);
  const float reward = terminal ? 1.0f : 0.0f;

  Replay& replay = agent.replay();
  uint32_t slot_s = 0, slot_next = 0;
  bool is_new = false;
  ASSERT_TRUE(replay.acquire_frame(s.data(), &slot_s, &is_new).ok());
  ASSERT_TRUE(replay.acquire_frame(s_next.data(), &slot_next, &is_new).ok());
  float values[4];
  const uint8_t* one[1];
  auto max_of = [](const float* v) {
    return std::fmax(std::fmax(v[0], v[1]), std::fmax(v[2], v[3]));
  };
  float p_s = 0, p_next = 0;
  // The agent's cached potentials are what the target uses; compute them through P directly.
  if (shaping) {
    std::vector<uint8_t> scratch(Network::scratch_bytes(agent.p().config()));
    one[0] = s.data();
    ASSERT_TRUE(agent.p().forward(one, 1, values, scratch.data(), scratch.size()).ok());
    p_s = max_of(values);
    one[0] = s_next.data();
    ASSERT_TRUE(agent.p().forward(one, 1, values, scratch.data(), scratch.size()).ok());
    p_next = max_of(values);
    replay.set_potential(slot_s, p_s);
    replay.set_potential(slot_next, p_next);
  }
  replay.add(slot_s, kActionRight, reward, terminal, slot_next);

  std::vector<uint8_t> scratch(Network::scratch_bytes(agent.q().config()));
  one[0] = s_next.data();
  ASSERT_TRUE(agent.q_target().forward(one, 1, values, scratch.data(), scratch.size()).ok());
  const double bootstrap = max_of(values);
  one[0] = s.data();
  ASSERT_TRUE(agent.q().forward(one, 1, values, scratch.data(), scratch.size()).ok());
  const double q_sa = values[kActionRight];
  const double gamma = config.gamma;
  double y = reward;
  if (!terminal) y += gamma * bootstrap + (shaping ? gamma * p_next - p_s : 0.0);
  const double d = q_sa - y;
  const double huber = std::fabs(d) <= 1.0 ? 0.5 * d * d : std::fabs(d) - 0.5;

  GradientStepStats stats;
  ASSERT_TRUE(agent.gradient_step(&stats).ok());
  EXPECT_NEAR(stats.loss_sum, huber, 1e-5 + 1e-4 * huber)
      << "shaping " << shaping << " terminal " << terminal;
  EXPECT_NEAR(stats.half_squared_sum, 0.5 * d * d, 1e-5 + 1e-4 * d * d);
}

TEST(Agent, TargetPlainNonTerminal) {
  check_single_transition_target(false, false);
}
TEST(Agent, TargetPlainTerminal) {
  check_single_transition_target(false, true);
}
TEST(Agent, TargetShapedNonTerminal) {
  check_single_transition_target(true, false);
}
TEST(Agent, TargetShapedTerminalIgnoresPotentials) {
  check_single_transition_target(true, true);
}

ProtocolConfig short_protocol(int64_t steps) {
  ProtocolConfig protocol;
  protocol.steps_per_epoch = steps;
  protocol.test_steps = 100;
  return protocol;
}

bool networks_equal(Agent& agent) {
  return std::memcmp(agent.q().parameters(), agent.q_target().parameters(),
                     agent.q().parameter_count() * sizeof(float)) == 0;
}

TEST(Agent, StaticTargetUpdatesEveryKGradientSteps) {
  // 300 steps with learning from replay size 64 on: gradient steps at env steps 64, 68, ..., 300,
  // i.e. (300 - 64) / 4 + 1 = 60 of them.
  for (int64_t period : {7, 6}) {
    AgentConfig config = small_agent_config(5);
    config.shaping = false;
    config.target_update = TargetUpdate::kStatic;
    config.target_period = period;
    AgentHarness h(5, config);
    ASSERT_TRUE(h.status.ok());
    ProtocolState state;
    EpochResult result;
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(300), state, nullptr, &result).ok());
    EXPECT_EQ(result.grad_steps, 60);
    EXPECT_EQ(result.target_updates, 60 / period);
    // Period 6 copied on the last step (60), so Q' = Q; period 7 copied at 56 and Q moved on.
    EXPECT_EQ(networks_equal(*h.agent), period == 6) << "period " << period;
  }
}

// Each adaptive rule with a threshold nothing can reach never copies, and one everything reaches
// copies on every gradient step.
TEST(Agent, AdaptiveRulesFollowTheirThresholds) {
  for (AdaptiveRule rule : {AdaptiveRule::kSum, AdaptiveRule::kCode, AdaptiveRule::kMean}) {
    for (float threshold : {0.0f, 1e9f}) {
      AgentConfig config = small_agent_config(5);
      config.shaping = false;
      config.adaptive_rule = rule;
      config.adaptive_threshold = threshold;
      AgentHarness h(5, config);
      ASSERT_TRUE(h.status.ok());
      ProtocolState state;
      EpochResult result;
      ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(200), state, nullptr, &result).ok());
      EXPECT_EQ(result.grad_steps, 35);
      EXPECT_EQ(result.target_updates, threshold == 0.0f ? 0 : 35) << adaptive_rule_name(rule);
    }
  }
}

TEST(Agent, ShortRunMakesNoHeapAllocationsAfterStartup) {
  // The runner comes first: scratch sizes (and so the plan) count its workers.
  ThreadPool pool;
  ASSERT_TRUE(pool.start(2).ok());
  kernels::set_parallel_runner(&pool);
  AgentHarness h(5, small_agent_config(5));
  ASSERT_TRUE(h.status.ok());
  // The workers must have started before counting: a starting thread may allocate (under ASan).
  parallel_run(
      &pool, [](void*, int, int) {}, nullptr);
  const uint64_t before = heap_guard::allocation_count();
  ASSERT_TRUE(h.train_potential().ok());
  ProtocolState state;
  EpochResult result;
  for (int epoch = 0; epoch < 2; ++epoch) {
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(200), state, nullptr, &result).ok());
  }
  EXPECT_EQ(heap_guard::allocation_count(), before);
  kernels::set_parallel_runner(nullptr);
  EXPECT_EQ(h.arena.high_water(), h.plan.total_bytes());
  EXPECT_GT(result.grad_steps, 0);
}

// Same seed, same build, same thread count: the same weights and scores, bit for bit; and
// (because each GEMM output element has one owner) the same for 1 and 2 threads.
TEST(Agent, RunsAreDeterministicAcrossRepeatsAndThreadCounts) {
  uint32_t crcs[3];
  int64_t updates[3];
  for (int run = 0; run < 3; ++run) {
    ThreadPool pool;
    ASSERT_TRUE(pool.start(run == 2 ? 2 : 1).ok());
    kernels::set_parallel_runner(&pool);
    AgentHarness h(5, small_agent_config(5));
    ASSERT_TRUE(h.status.ok());
    ASSERT_TRUE(h.train_potential().ok());
    ProtocolState state;
    EpochResult result;
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(400), state, nullptr, &result).ok());
    crcs[run] = h.weights_crc();
    updates[run] = result.target_updates;
    kernels::set_parallel_runner(nullptr);
  }
  EXPECT_EQ(crcs[0], crcs[1]);
  EXPECT_EQ(crcs[0], crcs[2]);
  EXPECT_EQ(updates[0], updates[1]);
  EXPECT_EQ(updates[0], updates[2]);
}

// The target cache (max Q'(s') kept per frame slot between copies of Q', Q' run only on the
// distinct uncached frames of a minibatch) is pure memoisation: a run with it ends with the same
// weights bit for bit as one that runs Q' on every s', for static updates (Q' frozen for 5 steps
// at a time) and adaptive ones (copies whenever the loss allows), plain and shaped. A cache that
// missed an invalidation (a copy, a slot reused for another frame) would train on stale targets.
TEST(Agent, TargetCacheLeavesEveryWeightAsWithout) {
  struct Setting {
    bool shaping;
    TargetUpdate update;
  };
  for (const Setting setting :
       {Setting{false, TargetUpdate::kStatic}, Setting{true, TargetUpdate::kAdaptive}}) {
    uint32_t crcs[2];
    int64_t updates[2];
    for (int cached = 0; cached < 2; ++cached) {
      AgentConfig config = small_agent_config(5);
      config.shaping = setting.shaping;
      config.target_update = setting.update;
      config.target_period = 5;
      config.adaptive_threshold = 3.0f;  // copies on some steps, not all
      config.cache_target_values = cached == 1;
      AgentHarness h(5, config);
      ASSERT_TRUE(h.status.ok()) << h.status.message();
      if (setting.shaping) {
        ASSERT_TRUE(h.train_potential().ok());
      }
      ProtocolState state;
      EpochResult result;
      ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(400), state, nullptr, &result).ok());
      crcs[cached] = h.weights_crc();
      updates[cached] = result.target_updates;
      EXPECT_GT(result.target_updates, 0) << result.grad_steps;
      EXPECT_LT(result.target_updates, result.grad_steps);
    }
    EXPECT_EQ(crcs[0], crcs[1]) << "shaping " << setting.shaping;
    EXPECT_EQ(updates[0], updates[1]) << "shaping " << setting.shaping;
  }
}

// Merging repeated frames of a minibatch (Q(s) once per distinct frame, the items' output
// gradients summed) against the per-item step, on the same replay, the same weights and the same
// sampled batch: the epoch only fills the replay (replay_start is past its steps), so both agents
// take their first gradient step from the initial weights. (Letting the epoch train would let
// the two weight sets drift apart by rounding from the first step on, and then no loss need
// match.) The 5x5 grid has 25 frames, so a batch of 32 always repeats some. Loss and Q(s) are
// computed by the same operations per frame, hence bit-identical on every kernel path. Each weight
// gradient is the same sum of products, reassociated: with n the longest such sum (conv1's filter
// gradient: 32 images x 400 positions) the two differ by at most 2 gamma_n sum|products|;
// sum|products| is not available here, so the check uses |g| summed over the tensor as a stand-in
// scale (a conv gradient is a sum of same-signed and opposite-signed products alike, which makes
// this the looser side) and additionally asks for 5 significant digits on the largest entry of each
// tensor.
// The gradients of an agent's first gradient step, read back from its optimiser: fc1's are never
// stored (the update is fused into their GEMM), but from a zero state centred RMSProp's running
// mean is g = (1 - rho) d, rounded once, so d = g / (1 - rho) within two roundings (2^-23
// relative), far inside every tolerance these tests use.
std::vector<float> first_step_gradients(const Agent& agent) {
  const Optimizer& optimizer = agent.q_optimizer();
  EXPECT_EQ(optimizer.step_count(), 1u);
  EXPECT_EQ(optimizer.config().kind, OptimizerKind::kCentredRmsProp);
  const float one_minus_rho = 1.0f - optimizer.config().rho;
  const size_t count = agent.q().parameter_count();
  std::vector<float> gradients(count);
  for (size_t i = 0; i < count; ++i)
    gradients[i] = optimizer.state()[i] / one_minus_rho;
  return gradients;
}

TEST(Agent, MergedRepeatedFramesGiveTheSameLossAndGradientsWithinRounding) {
  AgentConfig base = small_agent_config(5);
  base.shaping = false;
  base.replay_start = 1000;
  std::vector<float> gradients[2];
  float losses[2];
  for (int merged = 0; merged < 2; ++merged) {
    AgentConfig config = base;
    config.merge_repeated_frames = merged == 1;
    AgentHarness h(5, config);
    ASSERT_TRUE(h.status.ok()) << h.status.message();
    ProtocolState state;
    EpochResult result;
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(200), state, nullptr, &result).ok());
    ASSERT_EQ(result.grad_steps, 0) << "the epoch must only fill the replay";
    GradientStepStats stats;
    ASSERT_TRUE(h.agent->gradient_step(&stats).ok());
    gradients[merged] = first_step_gradients(*h.agent);
    losses[merged] = stats.loss_sum;
  }
  EXPECT_EQ(losses[0], losses[1]);
  const bool any_difference = gradients[0] != gradients[1];
  EXPECT_TRUE(any_difference) << "a batch of 32 on 25 frames must repeat some: nothing merged?";
  for (int t = 0; t < kTensorCount; ++t) {
    const ParameterTensor tensor = Network::tensor(4, 1, t);
    double scale = 0;
    double largest = 0;
    double worst = 0;
    for (size_t i = tensor.offset; i < tensor.offset + tensor.count; ++i) {
      scale += std::fabs(gradients[0][i]);
      largest = std::max(largest, static_cast<double>(std::fabs(gradients[0][i])));
      worst = std::max(worst, static_cast<double>(std::fabs(gradients[0][i] - gradients[1][i])));
    }
    const double n = 32.0 * 400.0;
    const double gamma = n * 0x1p-24 / (1.0 - n * 0x1p-24);
    EXPECT_LE(worst, 2.0 * gamma * scale) << tensor.name;
    EXPECT_LE(worst, 1e-5 * largest) << tensor.name;
  }
}

// A few real gradient steps on this machine's path (AVX-512 or AVX2 on x86, NEON on aarch64,
// emulated there) against the scalar reference path, from the same initial weights, replay and
// sampled batches. The first step's gradients differ only by the order of float sums: every
// kernel forms the same products and sums them in another order, so each gradient entry, a sum
// of products of activations each itself such a sum, is off by a few gamma_n times the sum of
// the magnitudes along its chain. The check asks for 1e-4 of each tensor's largest entry (70
// times the largest gap measured on AVX2, 1.4e-6 on conv1's weights; a wrong tile, mask or tail
// changes entries by their own size). The losses of the later steps (after
// updates from slightly different gradients) agree to 1e-4 relative.
TEST(Agent, GradientStepsOnThisPathMatchTheScalarPathWithinRounding) {
  const kernels::KernelPath simd = kernels::default_kernel_path();
  if (simd == kernels::KernelPath::kScalar) GTEST_SKIP() << "this machine runs the scalar path";
  AgentConfig config = small_agent_config(5);
  config.shaping = false;
  config.replay_start = 1000;  // the epoch only fills the replay
  config.batch = 8;            // cheap under emulation
  constexpr int kSteps = 3;
  std::vector<float> gradients[2];
  float losses[2][kSteps];
  for (int scalar = 0; scalar < 2; ++scalar) {
    ASSERT_TRUE(kernels::set_kernel_path(scalar == 1 ? kernels::KernelPath::kScalar : simd).ok());
    AgentHarness h(5, config);
    ASSERT_TRUE(h.status.ok()) << h.status.message();
    ProtocolState state;
    EpochResult result;
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, short_protocol(100), state, nullptr, &result).ok());
    ASSERT_EQ(result.grad_steps, 0);
    for (int step = 0; step < kSteps; ++step) {
      GradientStepStats stats;
      ASSERT_TRUE(h.agent->gradient_step(&stats).ok());
      losses[scalar][step] = stats.loss_sum;
      if (step == 0) gradients[scalar] = first_step_gradients(*h.agent);
    }
  }
  ASSERT_TRUE(kernels::set_kernel_path(simd).ok());
  for (int t = 0; t < kTensorCount; ++t) {
    const ParameterTensor tensor = Network::tensor(4, 1, t);
    double largest = 0;
    double worst = 0;
    for (size_t i = tensor.offset; i < tensor.offset + tensor.count; ++i) {
      largest = std::max(largest, static_cast<double>(std::fabs(gradients[1][i])));
      worst = std::max(worst, static_cast<double>(std::fabs(gradients[0][i] - gradients[1][i])));
    }
    EXPECT_GT(largest, 0.0) << tensor.name;
    EXPECT_LE(worst, 1e-4 * largest) << tensor.name << " on " << kernels::kernel_path_name(simd);
  }
  for (int step = 0; step < kSteps; ++step) {
    EXPECT_NEAR(losses[0][step], losses[1][step], 1e-4 * std::fabs(losses[1][step]))
        << "step " << step;
  }
}

// The reference code's option: Q (and Q') start from the trained P.
TEST(Agent, InitQFromPCopiesTheTrainedPotential) {
  AgentConfig config = small_agent_config(5);
  config.shaping = false;
  config.init_q_from_p = true;
  AgentHarness h(5, config);
  ASSERT_TRUE(h.status.ok()) << h.status.message();
  const size_t bytes = h.agent->q().parameter_count() * sizeof(float);
  EXPECT_NE(std::memcmp(h.agent->q().parameters(), h.agent->p().parameters(), bytes), 0);
  ASSERT_TRUE(h.train_potential().ok());
  EXPECT_EQ(std::memcmp(h.agent->q().parameters(), h.agent->p().parameters(), bytes), 0);
  EXPECT_EQ(std::memcmp(h.agent->q_target().parameters(), h.agent->p().parameters(), bytes), 0);
}

TEST(Agent, ValidateNamesTheBadValue) {
  AgentConfig config = small_agent_config(5);
  config.batch = 0;
  Status status = Agent::validate(config);
  EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
  EXPECT_NE(std::string(status.message()).find("batch 0"), std::string::npos);
  config = small_agent_config(5);
  config.gamma = 1.5f;
  EXPECT_FALSE(Agent::validate(config).ok());
  config = small_agent_config(5);
  config.max_demonstrations = 0;  // shaping on needs room for demonstrations
  EXPECT_EQ(Agent::validate(config).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace rls::models
