#include "models/a2c.h"

#include <cmath>
#include <cstring>

namespace rls::models {
namespace {

constexpr size_t kFrame = static_cast<size_t>(kFrameBytes);

NetworkConfig net_config(const A2cConfig& config) {
  return NetworkConfig{config.actors * config.rollout, config.actions + 1, true, config.history};
}
NetworkConfig potential_config(const A2cConfig& config) {
  const int batch = config.actors > config.potential.batch ? config.actors : config.potential.batch;
  return NetworkConfig{batch, config.actions, true, config.history};
}

size_t shared_scratch_bytes(const A2cConfig& config) {
  size_t bytes = Network::scratch_bytes(net_config(config));
  if (config.shaping) {
    const size_t potential = Network::scratch_bytes(potential_config(config));
    if (potential > bytes) bytes = potential;
  }
  return bytes;
}

bool finite_in(float value, float low, float high) {
  return std::isfinite(value) && value >= low && value <= high;
}

}  // namespace

OptimizerConfig a2c_optimizer_defaults() {
  OptimizerConfig config = centred_rmsprop_defaults();
  config.learning_rate = 0.0003f;
  config.rho = 0.99f;
  config.epsilon = 0.00001f;
  return config;
}

Status A2c::validate(const A2cConfig& config) {
  if (config.actions < 2 || config.actions > 16) {
    return Status::Error(StatusCode::kOutOfRange, "a2c: %d actions, allowed 2..16", config.actions);
  }
  if (config.actors < 1 || config.actors > kMaxActors) {
    return Status::Error(StatusCode::kOutOfRange, "a2c: %d actors, allowed 1..%d", config.actors,
                         kMaxActors);
  }
  if (config.rollout < 1 || config.rollout > kMaxRollout) {
    return Status::Error(StatusCode::kOutOfRange, "a2c: rollout of %d steps, allowed 1..%d",
                         config.rollout, kMaxRollout);
  }
  if (!finite_in(config.gamma, 0.0f, 1.0f)) {
    return Status::Error(StatusCode::kOutOfRange, "a2c: gamma %g outside 0..1",
                         static_cast<double>(config.gamma));
  }
  if (!finite_in(config.loss.value_coef, 0.0f, 1000.0f) ||
      !finite_in(config.loss.entropy_coef, 0.0f, 1000.0f) ||
      !finite_in(config.max_grad_norm, 0.0f, 1e9f)) {
    return Status::Error(StatusCode::kOutOfRange,
                         "a2c: value coefficient %g, entropy coefficient %g or gradient-norm "
                         "clip %g outside 0..1000 (clip 0..1e9)",
                         static_cast<double>(config.loss.value_coef),
                         static_cast<double>(config.loss.entropy_coef),
                         static_cast<double>(config.max_grad_norm));
  }
  if (config.shaping && config.max_demonstrations < 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "a2c: P needs room for demonstrations (max_demonstrations >= 1)");
  }
  return Network::validate(net_config(config));
}

void A2c::list_blocks(const A2cConfig& config, BlockList& own) {
  const size_t actors = static_cast<size_t>(config.actors);
  const size_t rows = actors * static_cast<size_t>(config.rollout);
  const size_t history = static_cast<size_t>(config.history);
  const size_t width = static_cast<size_t>(config.actions) + 1;
  if (config.shaping) {
    const size_t pairs = static_cast<size_t>(config.max_demonstrations);
    own.set_phases(run_phases::kPotentialTraining);
    own.add("demo_frames", pairs, &demo_frames_, kFrame);
    own.add("demo_actions", pairs, &demo_actions_);
    if (config.history > 1) own.add("demo_episode_starts", pairs, &demo_starts_);
    own.set_phases(Plan::kAllPhases);
    own.add("actor_potential", actors, &actor_potential_);
    own.add("potentials", actors * static_cast<size_t>(config.actions), &potentials_);
  }
  own.set_phases(Plan::kAllPhases);
  own.add("actor_state", actors, &actor_state_);
  own.add("actor_history", actors * history, &actor_history_, kFrame);
  // Written by the steps after P is trained (the resume loads it).
  own.set_phases(run_phases::kLearning);
  own.add("rollout_frames", rows * history, &rollout_frames_, kFrame);
  own.set_phases(Plan::kAllPhases);
  own.add("rollout_actions", rows, &rollout_actions_);
  own.add("rollout_rewards", rows, &rollout_rewards_);
  own.add("rollout_terminals", rows, &rollout_terminals_);
  own.add("returns", rows, &returns_);
  own.add("outputs", rows * width, &outputs_);
  own.add("grad", rows * width, &grad_);
  own.add("bootstrap", actors, &bootstrap_);
  own.add("frame_list", rows * history, &frame_list_);
  own.add("test_history", history, &test_history_, kFrame);
  own.add_bytes("scratch", shared_scratch_bytes(config), &scratch_);
}

void A2c::lay_out(const A2cConfig& config, Plan& layout) {
  namespace phases = run_phases;
  A2c sizing;  // only the sizes are read
  BlockList own("a2c");
  sizing.list_blocks(config, own);
  phases::name_phases(layout);
  // The learner's gradients and backward scratch live in its updates, its activations whenever
  // it runs forward; the optimiser's state from the first update on (zeroed once P is trained).
  Network::plan(net_config(config), "ac", layout, phases::learner_network_phases());
  layout.set_phases(phases::kLearning);
  Optimizer::plan(config.optimizer, Network::parameter_count(config.actions + 1, config.history),
                  "ac.optimizer", layout);
  layout.set_phases(Plan::kAllPhases);
  if (config.shaping) {
    Network::plan(potential_config(config), "p", layout, phases::potential_network_phases());
    layout.set_phases(phases::kPotentialTraining);
    PotentialTrainer::plan(config.potential, config.max_demonstrations, config.actions,
                           config.history, layout);
    layout.set_phases(Plan::kAllPhases);
  }
  own.plan(layout);
}

void A2c::plan(const A2cConfig& config, Plan& plan) {
  Plan layout;
  lay_out(config, layout);
  plan.add_layout(layout);
}

Status A2c::bind(const A2cConfig& config, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config));
  config_ = config;
  Plan layout;
  lay_out(config, layout);
  RLS_RETURN_IF_ERROR(arena.begin_layout(layout));
  RLS_RETURN_IF_ERROR(bind_blocks(config, arena));
  return arena.end_layout();
}

Status A2c::bind_blocks(const A2cConfig& config, Arena& arena) {
  BlockList own("a2c");
  list_blocks(config, own);
  RLS_RETURN_IF_ERROR(net_.bind(net_config(config), "ac", arena));
  RLS_RETURN_IF_ERROR(optimizer_.bind(config.optimizer,
                                      Network::parameter_count(config.actions + 1, config.history),
                                      "ac.optimizer", arena));
  if (config.shaping) {
    RLS_RETURN_IF_ERROR(p_.bind(potential_config(config), "p", arena));
    RLS_RETURN_IF_ERROR(potential_trainer_.bind(config.potential, config.max_demonstrations,
                                                config.actions, config.history, arena));
  }
  RLS_RETURN_IF_ERROR(own.bind(arena));
  scratch_bytes_ = shared_scratch_bytes(config);
  return Status::Ok();
}

void A2c::start_actor(Environment& env, int i) {
  env.reset();
  const size_t history = static_cast<size_t>(config_.history);
  uint8_t* frames = actor_history_ + static_cast<size_t>(i) * history * kFrame;
  env.observe(frames);
  for (size_t c = 1; c < history; ++c)
    std::memcpy(frames + c * kFrame, frames, kFrame);
  actor_state_[i] = env.save_state();
}

Status A2c::initialise(Environment& env) {
  if (env.action_count() != config_.actions) {
    return Status::Error(StatusCode::kInvalidArgument, "a2c: the task has %d actions, not %d",
                         env.action_count(), config_.actions);
  }
  for (int s = 0; s < kStreams; ++s)
    streams_[s].reseed(config_.seed, static_cast<uint64_t>(s + 1));
  net_.initialise(streams_[kInit]);
  if (config_.shaping) p_.initialise(streams_[kInit]);
  optimizer_.reset();
  counters_ = A2cCounters();
  progress_ = Progress();
  for (int i = 0; i < config_.actors; ++i)
    start_actor(env, i);
  return Status::Ok();
}

Status A2c::train_potential(int32_t count, PotentialReport* report) {
  if (!config_.shaping) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "a2c: this configuration has no potential network (shaping off)");
  }
  if (count < 1 || count > config_.max_demonstrations) {
    return Status::Error(StatusCode::kOutOfRange, "a2c: %d demonstrations, room for 1..%d", count,
                         config_.max_demonstrations);
  }
  if (demo_starts_ != nullptr && demo_starts_[0] != 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "a2c: the first demonstration does not begin an episode");
  }
  if (counters_.env_steps != 0 || counters_.updates != 0 || progress_.rollout_step != 0) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "a2c: P is trained before the first step (its training shares memory "
                         "with the learner's)");
  }
  RLS_RETURN_IF_ERROR(potential_trainer_.train(p_, demo_frames_, demo_starts_, demo_actions_, count,
                                               streams_[kPotentialTraining], scratch_,
                                               scratch_bytes_, report));
  progress_.potential_trained = 1;
  // P's training overlaid the optimiser's state: zero it again, as initialise() left it.
  optimizer_.reset();
  return potentials_of_actors(actor_potential_);
}

void A2c::actor_frames(const uint8_t** frames) const {
  const int history = config_.history;
  for (int i = 0; i < config_.actors; ++i) {
    for (int c = 0; c < history; ++c) {
      frames[i * history + c] =
          actor_history_ + (static_cast<size_t>(i) * history + static_cast<size_t>(c)) * kFrame;
    }
  }
}

Status A2c::potentials_of_actors(float* out) {
  actor_frames(frame_list_);
  RLS_RETURN_IF_ERROR(
      p_.forward(frame_list_, config_.actors, potentials_, scratch_, scratch_bytes_));
  const int actions = config_.actions;
  for (int i = 0; i < config_.actors; ++i) {
    const float* row = potentials_ + i * actions;
    out[i] = row[actor_critic::greedy_action(row, actions)];
  }
  return Status::Ok();
}

Status A2c::step(Environment& env) {
  const int actors = config_.actors;
  const int actions = config_.actions;
  const int width = actions + 1;
  const size_t stack_bytes = static_cast<size_t>(config_.history) * kFrame;
  const int t = progress_.rollout_step;
  float* outputs = outputs_ + static_cast<size_t>(t) * actors * width;
  actor_frames(frame_list_);
  RLS_RETURN_IF_ERROR(net_.forward(frame_list_, actors, outputs, scratch_, scratch_bytes_));
  for (int i = 0; i < actors; ++i) {
    const int row = t * actors + i;
    rollout_actions_[row] =
        actor_critic::sample_action(outputs + i * width, actions, streams_[kAct]);
    std::memcpy(rollout_frames_ + static_cast<size_t>(row) * stack_bytes,
                actor_history_ + static_cast<size_t>(i) * stack_bytes, stack_bytes);
  }
  for (int i = 0; i < actors; ++i) {
    const int row = t * actors + i;
    RLS_RETURN_IF_ERROR(env.restore_state(actor_state_[i]));
    const StepResult result = env.step(rollout_actions_[row]);
    ++counters_.env_steps;
    rollout_rewards_[row] = result.reward;
    rollout_terminals_[row] = result.terminal ? 1 : 0;
    if (result.terminal) {
      ++counters_.episodes;
      start_actor(env, i);
      continue;
    }
    uint8_t* frames = actor_history_ + static_cast<size_t>(i) * stack_bytes;
    std::memmove(frames, frames + kFrame, stack_bytes - kFrame);
    env.observe(frames + stack_bytes - kFrame);
    actor_state_[i] = env.save_state();
  }
  if (config_.shaping && progress_.potential_trained != 0) {
    // P of each actor's new state; after a terminal that is the next episode's start, whose
    // potential the next step needs, while the terminal step itself takes no F.
    RLS_RETURN_IF_ERROR(potentials_of_actors(bootstrap_));
    for (int i = 0; i < actors; ++i) {
      const int row = t * actors + i;
      if (rollout_terminals_[row] == 0) {
        rollout_rewards_[row] += config_.gamma * bootstrap_[i] - actor_potential_[i];
      }
      actor_potential_[i] = bootstrap_[i];
    }
  }
  ++progress_.rollout_step;
  if (progress_.rollout_step < config_.rollout) return Status::Ok();
  progress_.rollout_step = 0;
  return update();
}

Status A2c::update() {
  const int actors = config_.actors;
  const int actions = config_.actions;
  const int width = actions + 1;
  const int rows = actors * config_.rollout;
  const int history = config_.history;
  // V(s_T) under the parameters the rollout acted with.
  actor_frames(frame_list_);
  RLS_RETURN_IF_ERROR(net_.forward(frame_list_, actors, outputs_, scratch_, scratch_bytes_));
  for (int i = 0; i < actors; ++i)
    bootstrap_[i] = outputs_[i * width + actions];
  actor_critic::n_step_returns(rollout_rewards_, rollout_terminals_, bootstrap_, config_.rollout,
                               actors, config_.gamma, returns_);
  for (int row = 0; row < rows; ++row) {
    for (int c = 0; c < history; ++c) {
      frame_list_[row * history + c] =
          rollout_frames_ + (static_cast<size_t>(row) * history + static_cast<size_t>(c)) * kFrame;
    }
  }
  RLS_RETURN_IF_ERROR(net_.forward(frame_list_, rows, outputs_, scratch_, scratch_bytes_));
  actor_critic::LossStats stats;
  actor_critic::loss_gradient(outputs_, rollout_actions_, returns_, rows, actions, config_.loss,
                              grad_, &stats);
  RLS_RETURN_IF_ERROR(net_.backward(grad_, scratch_, scratch_bytes_));
  const float norm = actor_critic::clip_gradient_norm(net_.gradients(), net_.parameter_count(),
                                                      config_.max_grad_norm);
  RLS_RETURN_IF_ERROR(optimizer_.step(net_.parameters(), net_.gradients()));
  ++counters_.updates;
  counters_.policy_loss += stats.policy_loss;
  counters_.value_loss += stats.value_loss;
  counters_.entropy += stats.entropy;
  counters_.grad_norm += norm;
  ++counters_.statistic_count;
  return Status::Ok();
}

int A2c::state_sections(StateSection* out) {
  const size_t actors = static_cast<size_t>(config_.actors);
  const size_t rows = actors * static_cast<size_t>(config_.rollout);
  const size_t stack = static_cast<size_t>(config_.history) * kFrame;
  int n = 0;
  auto add = [&](const char* name, void* data, size_t bytes) { out[n++] = {name, data, bytes}; };
  add("progress", &progress_, sizeof(progress_));
  add("counters", &counters_, sizeof(counters_));
  add("streams", streams_, sizeof(streams_));
  add("ac.parameters", net_.parameters(), net_.parameter_count() * sizeof(float));
  add("ac.optimizer.state", optimizer_.state(), optimizer_.state_count() * sizeof(float));
  if (config_.shaping) {
    add("p.parameters", p_.parameters(), p_.parameter_count() * sizeof(float));
    add("actor_potential", actor_potential_, actors * sizeof(float));
  }
  add("actor_state", actor_state_, actors * sizeof(int64_t));
  add("actor_history", actor_history_, actors * stack);
  add("rollout_frames", rollout_frames_, rows * stack);
  add("rollout_actions", rollout_actions_, rows * sizeof(int32_t));
  add("rollout_rewards", rollout_rewards_, rows * sizeof(float));
  add("rollout_terminals", rollout_terminals_, rows);
  return n;
}

Status A2c::check_loaded_state() const {
  if (progress_.rollout_step < 0 || progress_.rollout_step >= config_.rollout ||
      (progress_.potential_trained != 0 && progress_.potential_trained != 1) ||
      (progress_.potential_trained == 1 && !config_.shaping)) {
    return Status::Error(StatusCode::kDataLoss,
                         "a2c checkpoint: rollout step %d of %d, P trained %d: not a state a run "
                         "reaches",
                         progress_.rollout_step, config_.rollout, progress_.potential_trained);
  }
  if (counters_.env_steps < 0 || counters_.updates < 0 || counters_.episodes < 0 ||
      counters_.statistic_count < 0) {
    return Status::Error(StatusCode::kDataLoss, "a2c checkpoint: negative counters");
  }
  const int rows = progress_.rollout_step * config_.actors;
  for (int row = 0; row < rows; ++row) {
    if (rollout_actions_[row] < 0 || rollout_actions_[row] >= config_.actions ||
        rollout_terminals_[row] > 1) {
      return Status::Error(StatusCode::kDataLoss,
                           "a2c checkpoint: rollout row %d has action %d, terminal %d", row,
                           rollout_actions_[row], rollout_terminals_[row]);
    }
  }
  return Status::Ok();
}

void A2c::reset_statistics() {
  counters_.policy_loss = counters_.value_loss = counters_.entropy = counters_.grad_norm = 0;
  counters_.statistic_count = 0;
}

Status A2c::greedy_action(const uint8_t* const* frames, int* action) {
  float outputs[17];
  RLS_RETURN_IF_ERROR(net_.forward_one(frames, outputs, scratch_, scratch_bytes_));
  *action = actor_critic::greedy_action(outputs, config_.actions);
  return Status::Ok();
}

Status A2c::test_session(Environment& env, int max_steps, bool sampled, bool* success,
                         int* steps_taken) {
  env.reset();
  *success = false;
  const int history = config_.history;
  const size_t stack_bytes = static_cast<size_t>(history) * kFrame;
  const uint8_t* frames[layers::kMaxHistory];
  for (int c = 0; c < history; ++c)
    frames[c] = test_history_ + static_cast<size_t>(c) * kFrame;
  env.observe(test_history_);
  for (int c = 1; c < history; ++c)
    std::memcpy(test_history_ + static_cast<size_t>(c) * kFrame, test_history_, kFrame);
  int steps = 0;
  while (steps < max_steps) {
    float outputs[17];
    RLS_RETURN_IF_ERROR(net_.forward_one(frames, outputs, scratch_, scratch_bytes_));
    const int action = sampled
                           ? actor_critic::sample_action(outputs, config_.actions, streams_[kTest])
                           : actor_critic::greedy_action(outputs, config_.actions);
    const StepResult result = env.step(action);
    ++steps;
    if (result.terminal) {
      *success = result.reward > 0.0f;
      break;
    }
    std::memmove(test_history_, test_history_ + kFrame, stack_bytes - kFrame);
    env.observe(test_history_ + stack_bytes - kFrame);
  }
  if (steps_taken != nullptr) *steps_taken = steps;
  return Status::Ok();
}

}  // namespace rls::models
