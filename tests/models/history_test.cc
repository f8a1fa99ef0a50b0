// The agent's frame history (AgentConfig::history, --history K) against references written here:
// the stack of every stored transition rebuilt by hand from the states the task went through (the
// first frame repeated at an episode's start, then sliding, and again after every terminal,
// forced or reached), a naive replay that copies every stack's bytes (the same batches for the
// same seed, across the ring's wrap), the live stacks counted, and P's cached potential per
// stack.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <vector>

#include "models/agent.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/rng.h"

namespace rls::models {
namespace {

constexpr int kHistory = 4;
constexpr int kStates = 6;
constexpr int kGoal = kStates - 1;

// A corridor 0..5: action 0 left, 1 right; +1 and the end at 5, -1 for a move past 0. States 1
// and 3 show the same frame, as plain walls do, so frames alone do not name the place.
class Corridor final : public Environment {
 public:
  int action_count() const override { return 2; }
  void reset() override {
    state_ = 0;
    visited.push_back(Visit{state_, true});
  }
  StepResult step(int action) override {
    StepResult result{0.0f, false};
    if (action == 0) {
      if (state_ == 0) {
        result.reward = -1.0f;
      } else {
        --state_;
      }
    } else {
      ++state_;
    }
    if (state_ == kGoal) result = StepResult{1.0f, true};
    visited.push_back(Visit{state_, false});
    actions.push_back(action);
    rewards.push_back(result.reward);
    return result;
  }
  void observe(uint8_t* frame) const override { std::memset(frame, shade(state_), kFrameBytes); }
  int32_t state_id() const override { return state_; }

  static uint8_t shade(int state) {
    return static_cast<uint8_t>(state == 3 ? 60 : 20 + 40 * state);
  }

  struct Visit {
    int state;
    bool episode_start;
  };
  std::vector<Visit> visited;  // every state, in order; resets marked
  std::vector<int> actions;
  std::vector<float> rewards;

 private:
  int state_ = 0;
};

// A transition as a naive replay keeps it: the K frames of s and s' copied.
struct NaiveTransition {
  std::vector<uint8_t> state, next_state;
  int action;
  float reward;
  bool terminal;
};

std::vector<uint8_t> stack_bytes(const int (&states)[kHistory]) {
  std::vector<uint8_t> bytes(static_cast<size_t>(kHistory) * kFrameBytes);
  for (int c = 0; c < kHistory; ++c)
    std::memset(bytes.data() + static_cast<size_t>(c) * kFrameBytes, Corridor::shade(states[c]),
                kFrameBytes);
  return bytes;
}

std::vector<uint8_t> replay_stack_bytes(const Replay& replay, uint32_t slot) {
  const uint8_t* frames[kMaxReplayHistory];
  replay.state_frames(slot, frames);
  std::vector<uint8_t> bytes(static_cast<size_t>(kHistory) * kFrameBytes);
  for (int c = 0; c < kHistory; ++c)
    std::memcpy(bytes.data() + static_cast<size_t>(c) * kFrameBytes, frames[c], kFrameBytes);
  return bytes;
}

struct HistoryRig {
  explicit HistoryRig(bool shaping) {
    config.actions = 2;
    config.history = kHistory;
    config.batch = 8;
    config.replay.capacity = 37;  // wraps several times in the run below
    config.replay.frame_capacity = kStates;
    config.replay.stack_capacity = 2 * 37 + 2;
    config.replay_start = 20;
    config.epsilon_decay_steps = 200;
    config.shaping = shaping;
    config.potential.epochs = 5;
    config.train_every = 16;  // a few gradient steps: enough to run Q and Q' on stacks
    config.max_demonstrations = shaping ? 3 * kGoal : 0;
    config.seed = 5;
    Agent::plan(config, plan);
    EXPECT_TRUE(plan.status().ok()) << plan.status().message();
    region.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    arena = Arena(region.get(), plan.total_bytes());
    agent = std::make_unique<Agent>();
    status = agent->bind(config, arena);
  }
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  AgentConfig config;
  Plan plan;
  std::unique_ptr<uint8_t, Free> region;
  Arena arena;
  std::unique_ptr<Agent> agent;
  Status status;
};

// The stack of every transition from the visits: K states, oldest first, the episode's first
// state filling the history at its start.
std::vector<NaiveTransition> naive_transitions(const Corridor& env,
                                               const std::vector<bool>& terminals) {
  std::vector<NaiveTransition> out;
  int history[kHistory] = {};
  size_t step = 0;
  for (size_t v = 0; v < env.visited.size(); ++v) {
    const Corridor::Visit& visit = env.visited[v];
    if (visit.episode_start) {
      for (int& s : history)
        s = visit.state;
      continue;
    }
    NaiveTransition t;
    t.state = stack_bytes(history);
    for (int c = 0; c + 1 < kHistory; ++c)
      history[c] = history[c + 1];
    history[kHistory - 1] = visit.state;
    t.next_state = stack_bytes(history);
    t.action = env.actions[step];
    t.reward = env.rewards[step];
    t.terminal = terminals[step];
    out.push_back(std::move(t));
    ++step;
  }
  return out;
}

TEST(AgentHistory, StacksReplayAndBatchesMatchANaiveReplayOfCopiedStacks) {
  HistoryRig rig(/*shaping=*/false);
  ASSERT_TRUE(rig.status.ok()) << rig.status.message();
  Corridor env;
  std::vector<bool> terminals;
  constexpr int kSteps = 300;
  for (int t = 1; t <= kSteps; ++t) {
    // The epoch's last step, as the protocol forces it, every 13 steps.
    const bool forced = t % 13 == 0;
    bool ended = false;
    ASSERT_TRUE(rig.agent->train_step(env, forced, &ended).ok());
    terminals.push_back(ended);
  }
  ASSERT_GT(rig.agent->counters().grad_steps, 0);  // gradient steps ran on stacks too
  const std::vector<NaiveTransition> naive = naive_transitions(env, terminals);
  ASSERT_EQ(naive.size(), static_cast<size_t>(kSteps));
  int episode_starts = 0;
  for (const Corridor::Visit& v : env.visited)
    episode_starts += v.episode_start ? 1 : 0;
  EXPECT_GT(episode_starts, 10);  // forced and reached terminals both started new episodes

  // The ring holds transition t at t % capacity, as the naive ring does.
  const Replay& replay = rig.agent->replay();
  const int64_t capacity = rig.config.replay.capacity;
  ASSERT_EQ(replay.size(), capacity);
  const Replay::View view = replay.view();
  std::vector<const NaiveTransition*> ring(static_cast<size_t>(capacity));
  for (size_t t = naive.size() - static_cast<size_t>(capacity); t < naive.size(); ++t)
    ring[t % static_cast<size_t>(capacity)] = &naive[t];
  std::set<std::vector<uint8_t>> live;
  for (int64_t i = 0; i < capacity; ++i) {
    SCOPED_TRACE(i);
    const NaiveTransition& want = *ring[static_cast<size_t>(i)];
    EXPECT_EQ(replay_stack_bytes(replay, view.frame_index[i]), want.state);
    EXPECT_EQ(replay_stack_bytes(replay, view.next_frame_index[i]), want.next_state);
    EXPECT_EQ(view.actions[i], want.action);
    EXPECT_EQ(view.rewards[i], want.reward);
    EXPECT_EQ(view.terminals[i] != 0, want.terminal);
    live.insert(want.state);
    live.insert(want.next_state);
  }
  // Every distinct stack stored once: those of the live transitions and the agent's own.
  if (rig.agent->current_slot() != Replay::kNoSlot) {
    live.insert(replay_stack_bytes(replay, rig.agent->current_slot()));
  }
  EXPECT_EQ(replay.stacks_in_use(), static_cast<int32_t>(live.size()));
  EXPECT_LE(replay.frames_in_use(), kStates - 1);  // five distinct frames: 1 and 3 look alike

  // The same seed draws the same batch from both.
  auto batch = std::make_unique<TransitionBatch>();
  Rng drawn(11, 3), naive_drawn(11, 3);
  ASSERT_TRUE(replay.sample(32, drawn, batch.get()).ok());
  for (int b = 0; b < 32; ++b) {
    const NaiveTransition& want = *ring[naive_drawn.uniform_below(static_cast<uint32_t>(capacity))];
    for (int c = 0; c < kHistory; ++c) {
      EXPECT_EQ(std::memcmp(batch->frames[b * kHistory + c],
                            want.state.data() + static_cast<size_t>(c) * kFrameBytes, kFrameBytes),
                0)
          << "item " << b << " frame " << c;
      EXPECT_EQ(
          std::memcmp(batch->next_frames[b * kHistory + c],
                      want.next_state.data() + static_cast<size_t>(c) * kFrameBytes, kFrameBytes),
          0)
          << "item " << b << " next frame " << c;
    }
    EXPECT_EQ(batch->actions[b], want.action);
    EXPECT_EQ(batch->terminals[b] != 0, want.terminal);
  }
}

TEST(AgentHistory, PotentialIsCachedPerStackAndPLearnsFromEpisodeHistories) {
  HistoryRig rig(/*shaping=*/true);
  ASSERT_TRUE(rig.status.ok()) << rig.status.message();
  // Three teacher episodes (always right), 5 pairs each, marked where each begins.
  Corridor teacher_env;
  Agent& agent = *rig.agent;
  int pairs = 0;
  for (int episode = 0; episode < 3; ++episode) {
    teacher_env.reset();
    for (int s = 0; s < kGoal; ++s, ++pairs) {
      teacher_env.observe(agent.demonstration_frames() + static_cast<size_t>(pairs) * kFrameBytes);
      agent.demonstration_actions()[pairs] = 1;
      agent.demonstration_episode_starts()[pairs] = s == 0 ? 1 : 0;
      teacher_env.step(1);
    }
  }
  PotentialReport report;
  ASSERT_TRUE(agent.train_potential(pairs, &report).ok());
  EXPECT_EQ(report.samples, pairs);
  Corridor env;
  for (int t = 0; t < 120; ++t) {
    bool ended = false;
    ASSERT_TRUE(agent.train_step(env, false, &ended).ok());
  }
  // Each live stack's cached potential is max P of its own K frames, computed by a batched
  // forward on that stack alone.
  const Replay& replay = agent.replay();
  const Replay::View view = replay.view();
  auto scratch = std::vector<uint8_t>(Network::scratch_bytes(agent.p().config()) + 64);
  int checked = 0;
  for (int32_t slot = 0; slot < view.stack_capacity; ++slot) {
    if (view.stack_ref_counts[slot] == 0) continue;
    const uint8_t* frames[kMaxReplayHistory];
    replay.state_frames(static_cast<uint32_t>(slot), frames);
    float values[2];
    ASSERT_TRUE(agent.p().forward(frames, 1, values, scratch.data(), scratch.size()).ok());
    const float best = values[0] > values[1] ? values[0] : values[1];
    EXPECT_EQ(replay.potential(static_cast<uint32_t>(slot)), best) << "stack " << slot;
    ++checked;
  }
  EXPECT_GT(checked, 5);
  // Refused: demonstrations whose first pair does not begin an episode.
  agent.demonstration_episode_starts()[0] = 0;
  EXPECT_EQ(agent.train_potential(pairs, &report).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace rls::models
