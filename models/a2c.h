// A2C, the synchronous advantage actor-critic (Mnih et al. 2016; OpenAI baselines' A2C), with the
// paper's reward shaping from demonstrations. No replay memory: `actors` copies of the task step
// in lock-step, one batched forward over them a step, and after `rollout` steps one update over
// the actors x rollout transitions of n-step returns bootstrapped from the value:
//   R_t = r_t + F_t + gamma R_{t+1}   (cut at a terminal; F = gamma max P(s') - max P(s), 0 at a
//                                      terminal step, as in the DQN agent's targets)
//   loss = mean[-A log pi(a|s) + c_v (R - V)^2 - c_e H(pi)],  A = R - V
// with the gradient's global norm clipped and the optimiser shared with DQN.
//
// The network is Table I's trunk with two heads in one output layer: actions policy logits, then
// one value (a two-headed layer is the same map as one layer with actions + 1 rows). The actors
// share one Environment: each keeps its own state (Environment::save_state) and is put back in it
// before its step, so N actors cost one task's memory, and the results do not depend on the
// thread count (the kernels' results do not; the actors step on the calling thread, in order).
// Everything is planned; after bind() nothing allocates.
#pragma once

#include <cstdint>

#include "models/actor_critic_loss.h"
#include "models/network.h"
#include "models/optimizer.h"
#include "models/potential_trainer.h"
#include "models/run_phases.h"
#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/status.h"

namespace rls::models {

// Centred RMSProp as the DQN's, at the settings A2C learns with on the navigation tasks
// (docs/DESIGN.md, "Actor-critic"): lr 0.0003, rho 0.99, epsilon 0.00001 inside the root.
OptimizerConfig a2c_optimizer_defaults();

struct A2cConfig {
  int actions = 4;
  int history = 1;  // frames per input, as the DQN agent's
  int actors = 16;
  int rollout = 5;
  float gamma = 0.99f;
  actor_critic::LossConfig loss;
  float max_grad_norm = 0.5f;  // 0: no clip
  OptimizerConfig optimizer = a2c_optimizer_defaults();
  bool shaping = true;
  PotentialTrainingConfig potential;
  int32_t max_demonstrations = 0;
  uint64_t seed = 1;
};

constexpr int kMaxActors = 256;
constexpr int kMaxRollout = 256;

struct A2cCounters {
  int64_t env_steps = 0;  // actor steps (actors per lock-step)
  int64_t updates = 0;
  int64_t episodes = 0;
  // Sums over the updates since the last reset_statistics().
  double policy_loss = 0, value_loss = 0, entropy = 0, grad_norm = 0;
  int64_t statistic_count = 0;
};

class A2c {
 public:
  static Status validate(const A2cConfig& config);
  static void plan(const A2cConfig& config, Plan& plan);
  Status bind(const A2cConfig& config, Arena& arena);

  // Network and P from the seed, the optimiser's state zeroed, every actor at the task's start.
  Status initialise(Environment& env);

  // Demonstrations, as the DQN agent takes them (models/agent.h). P's training blocks (these
  // among them) share bytes with the learner's (models/run_phases.h): write them after
  // initialise(), and train P before the first step (refused after it).
  uint8_t* demonstration_frames() { return demo_frames_; }
  int32_t* demonstration_actions() { return demo_actions_; }
  uint8_t* demonstration_episode_starts() { return demo_starts_; }
  Status train_potential(int32_t count, PotentialReport* report);

  // One lock-step of every actor (actors environment steps); an update after each rollout.
  Status step(Environment& env);
  // A test session from the task's start, greedy on the logits (what the firmware does) or
  // sampled from the policy with the test stream; *success when the goal is reached in max_steps.
  // The actors' states are untouched.
  Status test_session(Environment& env, int max_steps, bool sampled, bool* success,
                      int* steps_taken);
  // The first largest logit for the K frames of one state, oldest first.
  Status greedy_action(const uint8_t* const* frames, int* action);

  // The learner's whole mutable state as named byte ranges, in one order: what a checkpoint saves
  // and loads (models/a2c_checkpoint.h). The loader writes through them, so a resumed learner
  // continues bit for bit; everything else it holds is recomputed before it is read.
  struct StateSection {
    const char* name;
    void* data;
    size_t bytes;
  };
  static constexpr int kMaxStateSections = 16;
  int state_sections(StateSection* out);
  // Called after a load wrote the sections: refuses a state no run could have reached.
  Status check_loaded_state() const;

  void reset_statistics();
  const A2cConfig& config() const { return config_; }
  const A2cCounters& counters() const { return counters_; }
  int rollout_step() const { return progress_.rollout_step; }
  Network& net() { return net_; }
  const Network& net() const { return net_; }
  Network& p() { return p_; }
  Optimizer& optimizer() { return optimizer_; }
  const Optimizer& optimizer() const { return optimizer_; }
  bool potential_trained() const { return progress_.potential_trained != 0; }
  // The rollout in flight, step-major (row t * actors + i), for tests: the actions taken, the
  // shaped rewards and the terminal flags of its rollout_step() steps so far.
  const int32_t* rollout_actions() const { return rollout_actions_; }
  const float* rollout_rewards() const { return rollout_rewards_; }
  const uint8_t* rollout_terminals() const { return rollout_terminals_; }

 private:
  void list_blocks(const A2cConfig& config, BlockList& own);
  // The learner's blocks in a plan of their own, each in its phases (models/run_phases.h): P's
  // training blocks share bytes with the learning's. plan() adds it as one unit; bind() carves
  // it with Arena::begin_layout.
  static void lay_out(const A2cConfig& config, Plan& layout);
  Status bind_blocks(const A2cConfig& config, Arena& arena);
  // Puts actor i at the task's start with its history filled by the first frame.
  void start_actor(Environment& env, int i);
  // The N actors' current stacks as frame pointers (K each).
  void actor_frames(const uint8_t** frames) const;
  Status potentials_of_actors(float* out);
  Status update();

  A2cConfig config_;
  Network net_;  // trunk, logits and value: actions + 1 outputs
  Network p_;
  Optimizer optimizer_;
  PotentialTrainer potential_trainer_;
  A2cCounters counters_;
  enum Stream : int { kInit = 0, kAct = 1, kPotentialTraining = 2, kTest = 3, kStreams = 4 };
  Rng streams_[kStreams];
  // Where the learner stands, saved as one section.
  struct Progress {
    int32_t rollout_step = 0;  // lock-steps of the rollout in flight
    int32_t potential_trained = 0;
  } progress_;

  uint8_t* demo_frames_ = nullptr;
  int32_t* demo_actions_ = nullptr;
  uint8_t* demo_starts_ = nullptr;
  int64_t* actor_state_ = nullptr;      // actors: Environment::save_state
  uint8_t* actor_history_ = nullptr;    // actors x K frames, oldest first
  float* actor_potential_ = nullptr;    // actors: max P of the current state
  uint8_t* rollout_frames_ = nullptr;   // rollout x actors x K frames
  int32_t* rollout_actions_ = nullptr;  // rollout x actors
  float* rollout_rewards_ = nullptr;    // shaped
  uint8_t* rollout_terminals_ = nullptr;
  float* returns_ = nullptr;
  float* outputs_ = nullptr;  // rollout x actors x (actions + 1)
  float* grad_ = nullptr;
  float* potentials_ = nullptr;           // actors x actions, P's outputs
  float* bootstrap_ = nullptr;            // actors: V(s) after the rollout's last step
  const uint8_t** frame_list_ = nullptr;  // rollout x actors x K pointers
  uint8_t* test_history_ = nullptr;       // K frames of a test session
  void* scratch_ = nullptr;
  size_t scratch_bytes_ = 0;
};

}  // namespace rls::models
