// The DQN agent of the paper's Algorithm 1: epsilon-greedy on Q, a replay of distinct frames, a
// gradient step every few environment steps on the Huber TD loss, the target network Q' updated
// statically every K steps or adaptively when the minibatch loss is small, and (optionally) the
// reward shaped by a potential network P trained on demonstrations:
//   y = r                                       at a terminal transition
//   y = r + gamma * max Q'(s') + F(s, s')       otherwise, F = gamma max P(s') - max P(s)
// Everything it uses is planned and carved from one arena; after bind() it never allocates.
#pragma once

#include <cstdint>

#include "models/network.h"
#include "models/optimizer.h"
#include "models/potential_trainer.h"
#include "models/replay.h"
#include "models/run_phases.h"
#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/status.h"

namespace rls::models {

enum class TargetUpdate : uint8_t { kStatic = 0, kAdaptive = 1 };
// How the adaptive rule reduces the minibatch (docs/DESIGN.md): summed Huber <= threshold (the
// paper's Eq. 2 as the code reduces it), sqrt(summed Huber) < threshold (what the code tests),
// or mean of (Q - y)^2 / 2 <= threshold.
enum class AdaptiveRule : uint8_t { kSum = 0, kCode = 1, kMean = 2 };

const char* adaptive_rule_name(AdaptiveRule rule);

// The adaptive rule's decision for one minibatch: loss_sum is the summed Huber loss,
// half_squared_sum the sum of (Q - y)^2 / 2 over the `batch` transitions.
bool adaptive_update_due(AdaptiveRule rule, float threshold, float loss_sum, float half_squared_sum,
                         int batch);

struct AgentConfig {
  int actions = 4;
  // The agent sees its last `history` frames (K) as conv1's K channels, oldest first; at an
  // episode's start the first frame fills the whole history. 1 is the paper's single frame.
  int history = 1;
  int batch = 32;
  float gamma = 0.99f;
  float huber_delta = 1.0f;
  // Capacity 1,000,000; frame_capacity (and at K > 1 stack_capacity) set by the task (N*N for
  // the grid); its history is the agent's.
  ReplayConfig replay;
  int64_t replay_start = 500;
  float epsilon_start = 1.0f;
  float epsilon_end = 0.1f;
  int64_t epsilon_decay_steps = 100000;
  int train_every = 4;
  TargetUpdate target_update = TargetUpdate::kAdaptive;
  int64_t target_period = 500;  // gradient steps, static updates
  AdaptiveRule adaptive_rule = AdaptiveRule::kSum;
  float adaptive_threshold = 0.02f;
  OptimizerConfig q_optimizer = centred_rmsprop_defaults();
  bool shaping = true;
  bool init_q_from_p = false;  // the reference code's choice; the paper does not say so
  PotentialTrainingConfig potential;
  int32_t max_demonstrations = 0;  // (frame, action) pairs the demonstration block holds
  // Keep max_a Q'(s', a) per replay frame slot until Q' changes, and run Q' only on the distinct
  // frames of a minibatch that are not cached yet (as one batch). Q' is frozen between copies and
  // each frame's row of the batched forward is computed the same way in any batch, so targets
  // are bit-identical to running Q' on every s'; off runs Q' on all of them (the benchmark's
  // plain step).
  bool cache_target_values = true;
  // Run Q(s) once per distinct frame of a minibatch and back-propagate the sum of its items'
  // output gradients (a grid has only N*N frames, so a batch of 32 repeats some; a trained
  // agent's replay repeats its path's frames most). The loss and every Q(s) are bit-identical;
  // each weight gradient is the same sum of products in another order, so it differs from the
  // per-item computation only by float reassociation. A batch without repeats gives the same
  // bits either way.
  bool merge_repeated_frames = true;
  uint64_t seed = 1;
};

// Whether P exists in this configuration (shaping, or Q started from P).
inline bool uses_potential(const AgentConfig& config) {
  return config.shaping || config.init_q_from_p;
}

struct GradientStepStats {
  float loss_sum = 0;          // summed Huber loss over the minibatch
  float half_squared_sum = 0;  // sum of (Q - y)^2 / 2
  bool target_updated = false;
};

struct AgentCounters {
  int64_t env_steps = 0;
  int64_t grad_steps = 0;
  int64_t target_updates = 0;
  int64_t episodes = 0;
  double loss_accumulator = 0;  // summed loss of the gradient steps since the last reset
  int64_t loss_count = 0;
};

class Agent {
 public:
  static Status validate(const AgentConfig& config);
  static void plan(const AgentConfig& config, Plan& plan);
  Status bind(const AgentConfig& config, Arena& arena);

  // Initialises Q (and Q' = Q, P) from the seed and empties the replay.
  Status initialise();

  // Demonstrations: the caller (who knows the task's teacher) writes up to max_demonstrations
  // frames and actions here, then trains P on the first `count`. At K > 1 P learns from each
  // pair's history, so the caller also marks where episodes begin (1 at the first pair of each,
  // 0 elsewhere); at K = 1 there is no such block (null). P's training blocks (these among them)
  // share bytes with the learning's (models/run_phases.h): write them after initialise() (which
  // bind() calls), and train P before the first step (refused after it).
  uint8_t* demonstration_frames() { return demo_frames_; }
  int32_t* demonstration_actions() { return demo_actions_; }
  uint8_t* demonstration_episode_starts() { return demo_starts_; }
  Status train_potential(int32_t count, PotentialReport* report);

  // Starts an episode: resets the environment and observes the start.
  Status begin_episode(Environment& env);
  // One environment step of training: act epsilon-greedily, store the transition (terminal when
  // the episode ends or `force_terminal`, the epoch's last step), and take a gradient step when
  // due. Starts a new episode after a terminal one.
  Status train_step(Environment& env, bool force_terminal, bool* episode_ended);
  // One gradient step on a minibatch from the replay (exposed for tests and benchmarks).
  Status gradient_step(GradientStepStats* stats);
  // A greedy test session from the start; *success when the goal is reached within max_steps.
  Status test_session(Environment& env, int max_steps, bool* success, int* steps_taken);
  // Drops the episode in progress (releases its frame) so a new epoch starts clean.
  void end_episode();

  float epsilon() const;
  // argmax_a Q(state, a), the first maximum on ties; frames: the K frames of the state, oldest
  // first.
  Status greedy_action(const uint8_t* const* frames, int* action);

  const AgentConfig& config() const { return config_; }
  AgentCounters& counters() { return counters_; }
  const AgentCounters& counters() const { return counters_; }
  Network& q() { return q_; }
  const Network& q() const { return q_; }
  Network& q_target() { return q_target_; }
  const Network& q_target() const { return q_target_; }
  Network& p() { return p_; }
  const Network& p() const { return p_; }
  Optimizer& q_optimizer() { return optimizer_; }
  const Optimizer& q_optimizer() const { return optimizer_; }
  Replay& replay() { return replay_; }
  const Replay& replay() const { return replay_; }
  bool potential_trained() const { return potential_trained_; }
  void set_potential_trained(bool trained) { potential_trained_ = trained; }
  // The replay's state slot of the state the agent is in (a frame at K = 1, a stack above).
  uint32_t current_slot() const { return current_slot_; }

  // Random streams, saved and restored by checkpoints.
  static constexpr int kStreamCount = 4;
  Rng& stream(int index) { return streams_[index]; }
  const Rng& stream(int index) const { return streams_[index]; }
  void set_current_slot(uint32_t slot) { current_slot_ = slot; }

 private:
  // Its own blocks, walked by both plan() and bind() (the networks, optimiser, trainer and replay
  // plan theirs themselves), each carved into the member it names: the demonstrations (planned
  // after P's trainer) and the agent's working buffers (after the replay).
  void list_blocks(const AgentConfig& config, BlockList& demonstrations, BlockList& own);
  // The agent's blocks in a plan of their own, each in its phases (models/run_phases.h): P's
  // training blocks share bytes with the learning's. plan() adds it as one unit; bind() carves
  // it with Arena::begin_layout.
  static void lay_out(const AgentConfig& config, Plan& layout);
  Status bind_blocks(const AgentConfig& config, Arena& arena);
  Status max_potential(const uint8_t* const* frames, float* value);
  // row_max_[b] = max_a Q'(s'_b, a) for every non-terminal transition of batch_ (0 at terminals,
  // where the target does not use it).
  Status target_maxima();
  // Stores the observation just made as the next state of the history (the whole history at an
  // episode's start) and pins it: *slot is its state slot.
  Status store_observation(bool episode_start, uint32_t* slot);

  AgentConfig config_;
  Network q_;
  Network q_target_;
  Network p_;
  Optimizer optimizer_;
  PotentialTrainer potential_trainer_;
  Replay replay_;
  AgentCounters counters_;
  Rng streams_[kStreamCount];  // init, explore, replay sampling, P training
  bool potential_trained_ = false;

  uint8_t* demo_frames_ = nullptr;
  int32_t* demo_actions_ = nullptr;
  uint8_t* demo_starts_ = nullptr;  // K > 1
  uint8_t* observation_ = nullptr;  // the frame just observed
  // A test session's last K frames (K > 1), oldest first through test_order_.
  uint8_t* test_frames_ = nullptr;
  uint8_t* test_order_[layers::kMaxHistory];
  float* q_values_ = nullptr;       // [batch x actions] for Q(s)
  float* next_q_values_ = nullptr;  // [batch x actions] for Q'(s')
  float* grad_q_ = nullptr;         // [batch x actions]
  float* targets_ = nullptr;        // [batch]
  float* row_max_ = nullptr;        // [batch]
  TransitionBatch* batch_ = nullptr;
  // The target cache (cache_target_values): per frame slot, max Q'(frame) and the Q' generation
  // it was computed under (0: none).
  float* target_max_ = nullptr;
  uint64_t* target_stamp_ = nullptr;
  // Q(s) on the distinct frames of batch_ (first appearances in order); returns their count.
  Status online_forward(int* distinct);
  // The frames of one minibatch that Q' still has to see.
  uint32_t pending_slots_[TransitionBatch::kMaxBatch];
  const uint8_t* pending_frames_[TransitionBatch::kMaxBatch * kMaxReplayHistory];
  // Repeated frames (merge_repeated_frames): per frame slot, its index among the batch's distinct
  // frames (-1: not in this batch); per item, that index; Q and dQ of the distinct frames.
  int32_t* slot_to_distinct_ = nullptr;
  int32_t item_distinct_[TransitionBatch::kMaxBatch];
  const uint8_t* distinct_frames_[TransitionBatch::kMaxBatch * kMaxReplayHistory];
  float* distinct_values_ = nullptr;
  void* scratch_ = nullptr;
  size_t scratch_bytes_ = 0;
  uint32_t current_slot_ = Replay::kNoSlot;  // the frame of the state the agent is in
};

}  // namespace rls::models
