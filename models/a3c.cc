// A3C's memory, initialisation and one learner's rollout and update; the threads, the rounds of
// train_until, the test sessions and the checkpoint's sections are in a3c_run.cc.
#include "models/a3c.h"

#include <chrono>
#include <cstring>

namespace rls::models {
namespace {

constexpr size_t kFrame = static_cast<size_t>(kFrameBytes);
constexpr size_t kLine = 64;

NetworkConfig learner_net_config(const A2cConfig& config) {
  return NetworkConfig{config.rollout, config.actions + 1, true, config.history};
}
NetworkConfig learner_p_config(const A2cConfig& config) {
  return NetworkConfig{1, config.actions, false, config.history};
}
NetworkConfig shared_config(const A2cConfig& config) {
  return NetworkConfig{1, config.actions + 1, false, config.history};
}
NetworkConfig potential_config(const A2cConfig& config) {
  return NetworkConfig{config.potential.batch, config.actions, true, config.history};
}

size_t learner_scratch_bytes(const A2cConfig& config) {
  size_t bytes = Network::scratch_bytes(learner_net_config(config));
  if (config.shaping) {
    const size_t p = Network::scratch_bytes(learner_p_config(config));
    if (p > bytes) bytes = p;
  }
  return bytes;
}

size_t main_scratch_bytes(const A2cConfig& config) {
  size_t bytes = Network::scratch_bytes(shared_config(config));
  if (config.shaping) {
    const size_t p = Network::scratch_bytes(potential_config(config));
    if (p > bytes) bytes = p;
  }
  return bytes;
}

// Learner i's action stream: learner 0's is A2C's action stream (seed, 2).
uint64_t learner_stream(int i) {
  return 2 + (static_cast<uint64_t>(i) << 32);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Status A3c::validate(const A2cConfig& config) {
  if (config.actors < 1 || config.actors > kMaxA3cLearners) {
    return Status::Error(StatusCode::kOutOfRange, "a3c: %d learners, allowed 1..%d", config.actors,
                         kMaxA3cLearners);
  }
  if (config.optimizer.kind != OptimizerKind::kCentredRmsProp) {
    return Status::Error(StatusCode::kInvalidArgument, "a3c: shares centred RMSProp only");
  }
  RLS_RETURN_IF_ERROR(A2c::validate(config));
  RLS_RETURN_IF_ERROR(Network::validate(learner_net_config(config)));
  return Network::validate(potential_config(config));
}

void A3c::list_learner_blocks(const A2cConfig& config, Learner& l, BlockList& own) {
  const size_t rows = static_cast<size_t>(config.rollout);
  const size_t history = static_cast<size_t>(config.history);
  const size_t width = static_cast<size_t>(config.actions) + 1;
  own.add("rollout_frames", rows * history, &l.rollout_frames, kFrame);
  own.add("rollout_actions", rows, &l.rollout_actions);
  own.add("rollout_rewards", rows, &l.rollout_rewards);
  own.add("rollout_terminals", rows, &l.rollout_terminals);
  own.add("returns", rows, &l.returns);
  own.add("outputs", rows * width, &l.outputs);
  own.add("grad", rows * width, &l.grad);
  own.add("frame_list", rows * history, &l.frame_list);
  own.add_bytes("scratch", learner_scratch_bytes(config), &l.scratch);
}

void A3c::plan_learner(const A2cConfig& config, Plan& plan) {
  Learner sizing;  // only the sizes are read
  BlockList own("learner");
  list_learner_blocks(config, sizing, own);
  Network::plan(learner_net_config(config), "learner.ac", plan);
  if (config.shaping) Network::plan(learner_p_config(config), "learner.p", plan);
  own.plan(plan);
}

size_t A3c::learner_bytes(const A2cConfig& config) {
  Plan plan;
  plan_learner(config, plan);
  return (plan.total_bytes() + kLine - 1) / kLine * kLine;
}

void A3c::list_blocks(const A2cConfig& config, BlockList& own) {
  const size_t actors = static_cast<size_t>(config.actors);
  if (config.shaping) {
    const size_t pairs = static_cast<size_t>(config.max_demonstrations);
    own.add("demo_frames", pairs, &demo_frames_, kFrame);
    own.add("demo_actions", pairs, &demo_actions_);
    if (config.history > 1) own.add("demo_episode_starts", pairs, &demo_starts_);
  }
  own.add("learner_history", actors * static_cast<size_t>(config.history), &history_, kFrame);
  own.add("test_history", static_cast<size_t>(config.history), &test_history_, kFrame);
  own.add_bytes("scratch", main_scratch_bytes(config), &scratch_);
  own.add("learners", actors * learner_bytes(config), &learner_blocks_, 1, kLine);
}

void A3c::plan(const A2cConfig& config, Plan& plan) {
  A3c sizing;
  BlockList own("a3c");
  sizing.list_blocks(config, own);
  const size_t parameters = Network::parameter_count(config.actions + 1, config.history);
  Network::plan(shared_config(config), "shared", plan);
  Optimizer::plan(config.optimizer, parameters, "shared.optimizer", plan);
  if (config.shaping) {
    Network::plan(potential_config(config), "p", plan);
    PotentialTrainer::plan(config.potential, config.max_demonstrations, config.actions,
                           config.history, plan);
  }
  own.plan(plan);
}

Status A3c::bind(const A2cConfig& config, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config));
  config_ = config;
  BlockList own("a3c");
  list_blocks(config, own);
  const size_t parameters = Network::parameter_count(config.actions + 1, config.history);
  RLS_RETURN_IF_ERROR(shared_.bind(shared_config(config), "shared", arena));
  RLS_RETURN_IF_ERROR(optimizer_.bind(config.optimizer, parameters, "shared.optimizer", arena));
  if (config.shaping) {
    RLS_RETURN_IF_ERROR(p_.bind(potential_config(config), "p", arena));
    RLS_RETURN_IF_ERROR(potential_trainer_.bind(config.potential, config.max_demonstrations,
                                                config.actions, config.history, arena));
  }
  RLS_RETURN_IF_ERROR(own.bind(arena));
  scratch_bytes_ = main_scratch_bytes(config);
  shared_parameters_ = shared_.parameters();
  // The lock of layer l guards [layer_offset_[l], layer_offset_[l + 1]): its weight and bias.
  for (int l = 0; l < kLayerCount; ++l) {
    const ParameterTensor weight = Network::tensor(config.actions + 1, config.history, 2 * l);
    const ParameterTensor bias = Network::tensor(config.actions + 1, config.history, 2 * l + 1);
    if (weight.offset != layer_offset_[l] || bias.offset != weight.offset + weight.count) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "a3c: layer %d's tensors are not contiguous", l);
    }
    layer_offset_[l + 1] = bias.offset + bias.count;
  }
  const size_t bytes = learner_bytes(config);
  for (int i = 0; i < config.actors; ++i) {
    Learner& l = learners_[i];
    l.arena = Arena(learner_blocks_ + static_cast<size_t>(i) * bytes, bytes);
    BlockList blocks("learner");
    list_learner_blocks(config, l, blocks);
    RLS_RETURN_IF_ERROR(l.net.bind(learner_net_config(config), "learner.ac", l.arena));
    if (config.shaping) {
      RLS_RETURN_IF_ERROR(l.p.bind(learner_p_config(config), "learner.p", l.arena));
    }
    RLS_RETURN_IF_ERROR(blocks.bind(l.arena));
    l.scratch_bytes = learner_scratch_bytes(config);
  }
  return Status::Ok();
}

uint8_t* A3c::history_of(int i) const {
  return history_ + static_cast<size_t>(i) * static_cast<size_t>(config_.history) * kFrame;
}

void A3c::start_episode(int i) {
  Environment& env = *envs_[i];
  env.reset();
  uint8_t* frames = history_of(i);
  env.observe(frames);
  for (int c = 1; c < config_.history; ++c)
    std::memcpy(frames + static_cast<size_t>(c) * kFrame, frames, kFrame);
}

Status A3c::initialise(Environment* const* envs, Environment& test_env) {
  for (int i = 0; i < config_.actors; ++i) {
    if (envs[i] == nullptr || envs[i]->action_count() != config_.actions) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "a3c: learner %d's environment is missing or has not %d actions", i,
                           config_.actions);
    }
    for (int j = 0; j < i; ++j) {
      if (envs[j] == envs[i]) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "a3c: learners %d and %d share an environment", j, i);
      }
    }
    envs_[i] = envs[i];
  }
  test_env_ = &test_env;
  // A2C's streams: init (seed, 1), P's training (seed, 3), the test (seed, 4).
  main_streams_[kInit].reseed(config_.seed, 1);
  main_streams_[kPotentialTraining].reseed(config_.seed, 3);
  main_streams_[kTest].reseed(config_.seed, 4);
  shared_.initialise(main_streams_[kInit]);
  if (config_.shaping) p_.initialise(main_streams_[kInit]);
  optimizer_.reset();
  progress_ = Progress();
  total_ = A2cCounters();
  env_steps_.store(0);
  for (int i = 0; i < config_.actors; ++i) {
    counters_[i] = A2cCounters();
    cost_[i] = A3cLockCost();
    streams_[i].reseed(config_.seed, learner_stream(i));
    potential_[i] = 0;
    start_episode(i);
    env_state_[i] = envs_[i]->save_state();
  }
  return Status::Ok();
}

Status A3c::train_potential(int32_t count, PotentialReport* report) {
  if (!config_.shaping) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "a3c: this configuration has no potential network (shaping off)");
  }
  if (count < 1 || count > config_.max_demonstrations) {
    return Status::Error(StatusCode::kOutOfRange, "a3c: %d demonstrations, room for 1..%d", count,
                         config_.max_demonstrations);
  }
  if (demo_starts_ != nullptr && demo_starts_[0] != 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "a3c: the first demonstration does not begin an episode");
  }
  RLS_RETURN_IF_ERROR(potential_trainer_.train(p_, demo_frames_, demo_starts_, demo_actions_, count,
                                               main_streams_[kPotentialTraining], scratch_,
                                               scratch_bytes_, report));
  progress_.potential_trained = 1;
  for (int i = 0; i < config_.actors; ++i) {
    RLS_RETURN_IF_ERROR(learners_[i].p.copy_parameters_from(p_));
    RLS_RETURN_IF_ERROR(potential_of(i, &potential_[i]));
  }
  return Status::Ok();
}

Status A3c::potential_of(int i, float* out) {
  Learner& l = learners_[i];
  const uint8_t* frames[layers::kMaxHistory];
  for (int c = 0; c < config_.history; ++c)
    frames[c] = history_of(i) + static_cast<size_t>(c) * kFrame;
  float values[17];
  RLS_RETURN_IF_ERROR(l.p.forward(frames, 1, values, l.scratch, l.scratch_bytes));
  *out = values[actor_critic::greedy_action(values, config_.actions)];
  return Status::Ok();
}

void A3c::lock_layer(int layer, A3cLockCost& cost) {
  ++cost.acquisitions;
  if (layer_locks_[layer].try_lock()) return;
  ++cost.contended;
  const auto start = std::chrono::steady_clock::now();
  layer_locks_[layer].lock();
  cost.wait_seconds += seconds_since(start);
}

void A3c::snapshot(int i) {
  float* own = learners_[i].net.parameters();
  for (int l = 0; l < kLayerCount; ++l) {
    const size_t begin = layer_offset_[l];
    lock_layer(l, cost_[i]);
    std::memcpy(own + begin, shared_parameters_ + begin,
                (layer_offset_[l + 1] - begin) * sizeof(float));
    layer_locks_[l].unlock();
  }
}

Status A3c::apply(int i) {
  {
    std::lock_guard<std::mutex> lock(step_lock_);
    RLS_RETURN_IF_ERROR(optimizer_.begin_step());
  }
  const float* gradients = learners_[i].net.gradients();
  // Output layer first, as backward() hands them out.
  for (int l = kLayerCount - 1; l >= 0; --l) {
    const size_t begin = layer_offset_[l];
    lock_layer(l, cost_[i]);
    const Status status =
        optimizer_.update(shared_parameters_, gradients, begin, layer_offset_[l + 1] - begin);
    layer_locks_[l].unlock();
    RLS_RETURN_IF_ERROR(status);
  }
  return Status::Ok();
}

// One rollout and update of learner i, A2c::step's arithmetic for one actor.
Status A3c::rollout(int i) {
  const auto started = std::chrono::steady_clock::now();
  Learner& l = learners_[i];
  Environment& env = *envs_[i];
  A2cCounters& counters = counters_[i];
  const int actions = config_.actions;
  const int width = actions + 1;
  const int history = config_.history;
  const size_t stack_bytes = static_cast<size_t>(history) * kFrame;
  uint8_t* frames = history_of(i);
  const uint8_t* current[layers::kMaxHistory];
  for (int c = 0; c < history; ++c)
    current[c] = frames + static_cast<size_t>(c) * kFrame;
  const bool shaped = config_.shaping && progress_.potential_trained != 0;
  snapshot(i);
  for (int t = 0; t < config_.rollout; ++t) {
    float* outputs = l.outputs + static_cast<size_t>(t) * width;
    RLS_RETURN_IF_ERROR(l.net.forward(current, 1, outputs, l.scratch, l.scratch_bytes));
    l.rollout_actions[t] = actor_critic::sample_action(outputs, actions, streams_[i]);
    std::memcpy(l.rollout_frames + static_cast<size_t>(t) * stack_bytes, frames, stack_bytes);
    const StepResult result = env.step(l.rollout_actions[t]);
    ++counters.env_steps;
    env_steps_.fetch_add(1, std::memory_order_relaxed);
    l.rollout_rewards[t] = result.reward;
    l.rollout_terminals[t] = result.terminal ? 1 : 0;
    if (result.terminal) {
      ++counters.episodes;
      start_episode(i);
    } else {
      std::memmove(frames, frames + kFrame, stack_bytes - kFrame);
      env.observe(frames + stack_bytes - kFrame);
    }
    if (shaped) {
      // After a terminal this is the next episode's start, whose potential the next step needs.
      float next = 0;
      RLS_RETURN_IF_ERROR(potential_of(i, &next));
      if (!result.terminal) l.rollout_rewards[t] += config_.gamma * next - potential_[i];
      potential_[i] = next;
    }
  }
  env_state_[i] = env.save_state();
  float bootstrap[17];
  RLS_RETURN_IF_ERROR(l.net.forward(current, 1, bootstrap, l.scratch, l.scratch_bytes));
  const float value = bootstrap[actions];
  actor_critic::n_step_returns(l.rollout_rewards, l.rollout_terminals, &value, config_.rollout, 1,
                               config_.gamma, l.returns);
  const int rows = config_.rollout;
  for (int row = 0; row < rows; ++row) {
    for (int c = 0; c < history; ++c) {
      l.frame_list[row * history + c] =
          l.rollout_frames + (static_cast<size_t>(row) * history + static_cast<size_t>(c)) * kFrame;
    }
  }
  RLS_RETURN_IF_ERROR(l.net.forward(l.frame_list, rows, l.outputs, l.scratch, l.scratch_bytes));
  actor_critic::LossStats stats;
  actor_critic::loss_gradient(l.outputs, l.rollout_actions, l.returns, rows, actions, config_.loss,
                              l.grad, &stats);
  RLS_RETURN_IF_ERROR(l.net.backward(l.grad, l.scratch, l.scratch_bytes));
  const float norm = actor_critic::clip_gradient_norm(l.net.gradients(), l.net.parameter_count(),
                                                      config_.max_grad_norm);
  RLS_RETURN_IF_ERROR(apply(i));
  ++counters.updates;
  counters.policy_loss += stats.policy_loss;
  counters.value_loss += stats.value_loss;
  counters.entropy += stats.entropy;
  counters.grad_norm += norm;
  ++counters.statistic_count;
  cost_[i].busy_seconds += seconds_since(started);
  return Status::Ok();
}

}  // namespace rls::models
