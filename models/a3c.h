// A3C, the asynchronous advantage actor-critic (Mnih et al. 2016), with the paper's reward shaping
// from demonstrations. `actors` learner threads, each with its own environment, rollout, network
// copy and gradients; each, without waiting for the others, copies the shared parameters into its
// network, steps its environment `rollout` times (fewer never: a rollout crosses episode ends, cut
// in the returns), computes A2C's loss on those steps (models/a2c.h: n-step returns with F inside,
// 0 at a terminal) and applies its clipped gradient to the shared parameters with the shared
// centred RMSProp statistics, as the paper's shared RMSProp does.
//
// Sharing without a data race: the shared parameters and the optimiser's state are split by layer
// (conv1..3, fc1, out), each under its own mutex. A learner takes a layer's lock to copy that
// layer into its network and to apply its update to that layer, so no float is read while another
// thread writes it, and two learners can work on different layers at once. A learner's snapshot
// may mix layers from before and after another's update (as the paper's lock-free learners see);
// what it never sees is a torn float. Every learner counts the acquisitions that found the lock
// taken and the time it waited (lock_cost()).
//
// Not bit-reproducible with more than one thread: the order of the updates depends on the
// scheduler. Without start_threads() the learners run their rollouts in turn on the calling thread,
// which is deterministic; one learner that way is A2C with one actor, bit for bit (tests).
//
// Memory: the shared blocks (the shared network, its optimiser state, P and its trainer, the
// demonstrations) plus one block per learner, planned as a sub-plan of its own (its network with
// gradients and activations for `rollout` rows, P's copy, its rollout and scratch) carved into an
// arena over that block. Threads are created in start_threads(), before startup ends: after it
// nothing allocates.
#pragma once

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <mutex>
#include <thread>

#include "models/a2c.h"
#include "models/actor_critic_loss.h"
#include "models/network.h"
#include "models/optimizer.h"
#include "models/potential_trainer.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/status.h"

namespace rls::models {

// Above the paper's 16 and a machine's cores: each learner costs its own block (22 MB on 5x5).
constexpr int kMaxA3cLearners = 64;

// A2C's centred RMSProp at a third of its rate. Epsilon inside the root outweighs the clipped
// gradient's variance on nearly every parameter, so a step is lr / sqrt(epsilon) times the clipped
// gradient: every learner's update of `rollout` states, whose norm is above the clip, moves the
// shared parameters as far as A2C's clipped update of actors x rollout does, and at A2C's 0.0003
// the policy collapsed on the 5x5 grid (docs/DESIGN.md, "A3C").
inline OptimizerConfig a3c_optimizer_defaults() {
  OptimizerConfig config = a2c_optimizer_defaults();
  config.learning_rate = 0.0001f;
  return config;
}

// What the per-layer locks cost one learner (or all of them, summed).
struct A3cLockCost {
  int64_t acquisitions = 0;  // layer locks taken (snapshots and updates)
  int64_t contended = 0;     // of those, found taken by another learner
  double wait_seconds = 0;   // blocked on a taken lock
  double busy_seconds = 0;   // in rollouts and updates, waits included
};

class A3c {
 public:
  // A2C's configuration: actors are the learners, rollout each one's steps between updates.
  static Status validate(const A2cConfig& config);
  static void plan(const A2cConfig& config, Plan& plan);
  // One learner's block: its sub-plan's total, rounded up to whole 64-byte lines.
  static size_t learner_bytes(const A2cConfig& config);
  static void plan_learner(const A2cConfig& config, Plan& plan);
  Status bind(const A2cConfig& config, Arena& arena);

  A3c() = default;
  ~A3c();
  A3c(const A3c&) = delete;
  A3c& operator=(const A3c&) = delete;

  // The shared network and P from the seed, the optimiser zeroed, learner i at the start of
  // envs[i] (actors of them, distinct objects); test sessions run on test_env.
  Status initialise(Environment* const* envs, Environment& test_env);

  uint8_t* demonstration_frames() { return demo_frames_; }
  int32_t* demonstration_actions() { return demo_actions_; }
  uint8_t* demonstration_episode_starts() { return demo_starts_; }
  // Trains P and copies it to every learner.
  Status train_potential(int32_t count, PotentialReport* report);

  // One learner thread each, waiting for train_until(). Call before startup ends.
  Status start_threads();
  bool threaded() const { return threads_started_; }
  // Runs the learners until the environment steps reach env_steps_end (each finishes the rollout
  // it is in, so up to actors x rollout steps more) or *stop becomes non-zero; returns with every
  // learner paused between rollouts, which is where tests and checkpoints look.
  Status train_until(int64_t env_steps_end, const volatile std::sig_atomic_t* stop,
                     bool* interrupted);

  // A test session on the shared parameters (learners paused), as A2c::test_session.
  Status test_session(int max_steps, bool sampled, bool* success, int* steps_taken);

  // The checkpoint's state (models/a3c_checkpoint.h), as A2c's; no rollout is ever in flight.
  using StateSection = A2c::StateSection;
  static constexpr int kMaxStateSections = A2c::kMaxStateSections;
  // The "progress" section: P trained (0 or 1), then a reserved word.
  static constexpr size_t kProgressBytes = 8;
  int state_sections(StateSection* out);
  // After a load: refuses an impossible state and puts every learner's environment back.
  Status check_loaded_state();

  void reset_statistics();
  const A2cConfig& config() const { return config_; }
  // The learners' counters summed (valid while they are paused).
  const A2cCounters& counters() const { return total_; }
  A3cLockCost lock_cost() const;
  Network& shared_net() { return shared_; }
  Network& p() { return p_; }
  Optimizer& optimizer() { return optimizer_; }
  bool potential_trained() const { return progress_.potential_trained != 0; }

 private:
  struct Learner {
    Network net;  // the snapshot, its gradients and activations
    Network p;    // P's copy: a forward writes the network's activations, so one per thread
    Arena arena;
    uint8_t* rollout_frames = nullptr;  // rollout x K frames
    int32_t* rollout_actions = nullptr;
    float* rollout_rewards = nullptr;  // shaped
    uint8_t* rollout_terminals = nullptr;
    float* returns = nullptr;
    float* outputs = nullptr;  // rollout x (actions + 1)
    float* grad = nullptr;
    const uint8_t** frame_list = nullptr;  // rollout x K
    void* scratch = nullptr;
    size_t scratch_bytes = 0;
  };

  void list_blocks(const A2cConfig& config, BlockList& own);
  static void list_learner_blocks(const A2cConfig& config, Learner& l, BlockList& own);
  uint8_t* history_of(int i) const;
  void start_episode(int i);
  Status potential_of(int i, float* out);
  void snapshot(int i);
  Status rollout(int i);
  Status apply(int i);
  void lock_layer(int layer, A3cLockCost& cost);
  void learner_loop(int i);
  void sum_counters();

  A2cConfig config_;
  Network shared_;  // the shared parameters (inference: the test sessions' forward)
  float* shared_parameters_ = nullptr;
  Optimizer optimizer_;
  Network p_;
  PotentialTrainer potential_trainer_;
  Learner learners_[kMaxA3cLearners];
  Environment* envs_[kMaxA3cLearners] = {};
  Environment* test_env_ = nullptr;
  size_t layer_offset_[kLayerCount + 1] = {};

  // Learner i's state between rollouts: what a checkpoint saves.
  A2cCounters counters_[kMaxA3cLearners];
  Rng streams_[kMaxA3cLearners];  // learner i's action stream
  int64_t env_state_[kMaxA3cLearners] = {};
  float potential_[kMaxA3cLearners] = {};  // max P of the learner's current state
  uint8_t* history_ = nullptr;             // actors x K frames
  enum Stream : int { kInit = 0, kPotentialTraining = 1, kTest = 2, kStreams = 3 };
  Rng main_streams_[kStreams];
  struct Progress {
    int32_t potential_trained = 0;
    int32_t reserved = 0;
  } progress_;

  A2cCounters total_;
  A3cLockCost cost_[kMaxA3cLearners];

  uint8_t* demo_frames_ = nullptr;
  int32_t* demo_actions_ = nullptr;
  uint8_t* demo_starts_ = nullptr;
  uint8_t* learner_blocks_ = nullptr;
  uint8_t* test_history_ = nullptr;
  void* scratch_ = nullptr;
  size_t scratch_bytes_ = 0;

  // Shared between threads.
  std::mutex layer_locks_[kLayerCount];
  std::mutex step_lock_;  // the optimiser's step count
  std::atomic<int64_t> env_steps_{0};
  std::atomic<bool> stop_request_{false};
  std::mutex control_;
  std::condition_variable wake_;
  std::condition_variable paused_;
  uint64_t generation_ = 0;  // raised by train_until to start a round
  int64_t target_ = 0;
  int running_ = 0;
  bool quit_ = false;
  Status error_;
  std::thread threads_[kMaxA3cLearners];
  bool threads_started_ = false;
};

}  // namespace rls::models
