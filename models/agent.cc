#include "models/agent.h"

#include <cmath>
#include <cstring>

#include "kernels/elementwise.h"

namespace rls::models {
namespace {

enum Stream : int { kInitStream = 0, kExploreStream = 1, kSampleStream = 2, kPotentialStream = 3 };

static_assert(kMaxReplayHistory == layers::kMaxHistory, "the replay holds any history Q takes");

NetworkConfig online_config(const AgentConfig& config) {
  return NetworkConfig{config.batch, config.actions, true, config.history};
}
NetworkConfig target_config(const AgentConfig& config) {
  return NetworkConfig{config.batch, config.actions, false, config.history};
}
NetworkConfig potential_config(const AgentConfig& config) {
  const int batch = config.batch > config.potential.batch ? config.batch : config.potential.batch;
  return NetworkConfig{batch, config.actions, true, config.history};
}
ReplayConfig replay_config(const AgentConfig& config) {
  ReplayConfig replay = config.replay;
  replay.history = config.history;
  return replay;
}
size_t state_slots(const AgentConfig& config) {
  return static_cast<size_t>(config.history == 1 ? config.replay.frame_capacity
                                                 : config.replay.stack_capacity);
}

size_t shared_scratch_bytes(const AgentConfig& config) {
  size_t bytes = Network::scratch_bytes(online_config(config));
  const size_t target = Network::scratch_bytes(target_config(config));
  if (target > bytes) bytes = target;
  if (uses_potential(config)) {
    const size_t potential = Network::scratch_bytes(potential_config(config));
    if (potential > bytes) bytes = potential;
  }
  return bytes;
}

int first_argmax(const float* values, int count) {
  int best = 0;
  for (int i = 1; i < count; ++i) {
    if (values[i] > values[best]) best = i;
  }
  return best;
}

}  // namespace

const char* adaptive_rule_name(AdaptiveRule rule) {
  switch (rule) {
    case AdaptiveRule::kSum:
      return "sum";
    case AdaptiveRule::kCode:
      return "code";
    case AdaptiveRule::kMean:
      return "mean";
  }
  return "unknown";
}

bool adaptive_update_due(AdaptiveRule rule, float threshold, float loss_sum, float half_squared_sum,
                         int batch) {
  switch (rule) {
    case AdaptiveRule::kSum:
      return loss_sum <= threshold;
    case AdaptiveRule::kCode:
      return std::sqrt(loss_sum) < threshold;
    case AdaptiveRule::kMean:
      return half_squared_sum / static_cast<float>(batch) <= threshold;
  }
  return false;
}

Status Agent::validate(const AgentConfig& config) {
  if (config.actions < 2 || config.actions > 16) {
    return Status::Error(StatusCode::kOutOfRange, "agent: %d actions, allowed 2..16",
                         config.actions);
  }
  if (config.batch < 1 || config.batch > TransitionBatch::kMaxBatch) {
    return Status::Error(StatusCode::kOutOfRange, "agent: batch %d outside 1..%d", config.batch,
                         TransitionBatch::kMaxBatch);
  }
  if (!(config.gamma >= 0.0f && config.gamma <= 1.0f)) {
    return Status::Error(StatusCode::kOutOfRange, "agent: gamma %g outside 0..1",
                         static_cast<double>(config.gamma));
  }
  if (!(config.epsilon_start >= 0.0f && config.epsilon_start <= 1.0f) ||
      !(config.epsilon_end >= 0.0f && config.epsilon_end <= 1.0f)) {
    return Status::Error(StatusCode::kOutOfRange, "agent: epsilon %g -> %g outside 0..1",
                         static_cast<double>(config.epsilon_start),
                         static_cast<double>(config.epsilon_end));
  }
  if (config.epsilon_decay_steps < 1 || config.train_every < 1 || config.replay_start < 1) {
    return Status::Error(StatusCode::kOutOfRange,
                         "agent: epsilon decay, train-every and replay start must be >= 1");
  }
  if (config.target_update == TargetUpdate::kStatic && config.target_period < 1) {
    return Status::Error(StatusCode::kOutOfRange, "agent: target period %lld must be >= 1",
                         static_cast<long long>(config.target_period));
  }
  if (uses_potential(config) && config.max_demonstrations < 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "agent: P needs room for demonstrations (max_demonstrations >= 1)");
  }
  RLS_RETURN_IF_ERROR(Network::validate(online_config(config)));
  return Replay::validate(replay_config(config));
}

void Agent::list_blocks(const AgentConfig& config, BlockList& demonstrations, BlockList& own) {
  if (uses_potential(config)) {
    const size_t pairs = static_cast<size_t>(config.max_demonstrations);
    demonstrations.add("frames", pairs, &demo_frames_, kFrameBytes);
    demonstrations.add("actions", pairs, &demo_actions_);
    if (config.history > 1) demonstrations.add("episode_starts", pairs, &demo_starts_);
  }
  const size_t batch = static_cast<size_t>(config.batch);
  const size_t values = batch * static_cast<size_t>(config.actions);
  const size_t slots = state_slots(config);
  own.add("observation", 1, &observation_, kFrameBytes);
  if (config.history > 1) {
    own.add("test_frames", static_cast<size_t>(config.history), &test_frames_, kFrameBytes);
  }
  own.add("q_values", values, &q_values_);
  own.add("next_q_values", values, &next_q_values_);
  own.add("grad_q", values, &grad_q_);
  own.add("targets", batch, &targets_);
  own.add("row_max", batch, &row_max_);
  own.add("batch", 1, &batch_);
  if (config.merge_repeated_frames) {
    own.add("slot_to_distinct", slots, &slot_to_distinct_);
    own.add("distinct_values", values, &distinct_values_);
  }
  if (config.cache_target_values) {
    own.add("target_max", slots, &target_max_);
    own.add("target_stamp", slots, &target_stamp_);
  }
  own.add_bytes("scratch", shared_scratch_bytes(config), &scratch_);
}

void Agent::lay_out(const AgentConfig& config, Plan& layout) {
  namespace phases = run_phases;
  // Only the sizes are read: the targets of a sizing object are never written.
  Agent sizing;
  BlockList demonstrations("demonstrations");
  BlockList own("agent");
  sizing.list_blocks(config, demonstrations, own);
  phases::name_phases(layout);
  // Q's gradients and backward scratch live in its gradient steps, its activations whenever it
  // runs forward; Q' runs in the gradient steps only; the optimiser's state from the first
  // gradient step on (zeroed once P is trained).
  Network::plan(online_config(config), "q", layout, phases::learner_network_phases());
  NetworkPhases q_target;
  q_target.parameters = Plan::kAllPhases;
  q_target.activations = phases::kUpdate;
  Network::plan(target_config(config), "q_target", layout, q_target);
  layout.set_phases(phases::kLearning);
  Optimizer::plan(config.q_optimizer, Network::parameter_count(config.actions, config.history),
                  "q.optimizer", layout);
  layout.set_phases(Plan::kAllPhases);
  if (uses_potential(config)) {
    Network::plan(potential_config(config), "p", layout, phases::potential_network_phases());
    layout.set_phases(phases::kPotentialTraining);
    PotentialTrainer::plan(config.potential, config.max_demonstrations, config.actions,
                           config.history, layout);
    demonstrations.plan(layout);
    layout.set_phases(Plan::kAllPhases);
  }
  // The transitions are stored from the first step on, after P is trained.
  Replay::plan(replay_config(config), layout, phases::kLearning);
  own.plan(layout);
}

void Agent::plan(const AgentConfig& config, Plan& plan) {
  Plan layout;
  lay_out(config, layout);
  plan.add_layout(layout);
}

Status Agent::bind(const AgentConfig& config, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config));
  config_ = config;
  Plan layout;
  lay_out(config, layout);
  RLS_RETURN_IF_ERROR(arena.begin_layout(layout));
  RLS_RETURN_IF_ERROR(bind_blocks(config, arena));
  RLS_RETURN_IF_ERROR(arena.end_layout());
  return initialise();
}

Status Agent::bind_blocks(const AgentConfig& config, Arena& arena) {
  BlockList demonstrations("demonstrations");
  BlockList own("agent");
  list_blocks(config, demonstrations, own);
  RLS_RETURN_IF_ERROR(q_.bind(online_config(config), "q", arena));
  RLS_RETURN_IF_ERROR(q_target_.bind(target_config(config), "q_target", arena));
  RLS_RETURN_IF_ERROR(optimizer_.bind(config.q_optimizer,
                                      Network::parameter_count(config.actions, config.history),
                                      "q.optimizer", arena));
  if (uses_potential(config)) {
    RLS_RETURN_IF_ERROR(p_.bind(potential_config(config), "p", arena));
    RLS_RETURN_IF_ERROR(potential_trainer_.bind(config.potential, config.max_demonstrations,
                                                config.actions, config.history, arena));
  }
  RLS_RETURN_IF_ERROR(demonstrations.bind(arena));
  RLS_RETURN_IF_ERROR(replay_.bind(replay_config(config), arena));
  RLS_RETURN_IF_ERROR(own.bind(arena));
  if (config.merge_repeated_frames) {
    const size_t slots = state_slots(config);
    for (size_t i = 0; i < slots; ++i)
      slot_to_distinct_[i] = -1;  // no state of a batch yet
  }
  scratch_bytes_ = shared_scratch_bytes(config);
  return Status::Ok();
}

Status Agent::initialise() {
  for (int i = 0; i < kStreamCount; ++i)
    streams_[i].reseed(config_.seed, static_cast<uint64_t>(i + 1));
  q_.initialise(streams_[kInitStream]);
  RLS_RETURN_IF_ERROR(q_target_.copy_parameters_from(q_));
  if (uses_potential(config_)) p_.initialise(streams_[kInitStream]);
  optimizer_.reset();
  replay_.clear();
  counters_ = AgentCounters();
  potential_trained_ = false;
  current_slot_ = Replay::kNoSlot;
  if (target_stamp_ != nullptr) {
    std::memset(target_stamp_, 0, state_slots(config_) * sizeof(uint64_t));
  }
  return Status::Ok();
}

Status Agent::train_potential(int32_t count, PotentialReport* report) {
  if (!uses_potential(config_)) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "agent: this configuration has no potential network (shaping off)");
  }
  if (count < 1 || count > config_.max_demonstrations) {
    return Status::Error(StatusCode::kOutOfRange, "agent: %d demonstrations, room for 1..%d", count,
                         config_.max_demonstrations);
  }
  if (demo_starts_ != nullptr && demo_starts_[0] != 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "agent: the first demonstration does not begin an episode");
  }
  if (counters_.env_steps != 0 || counters_.grad_steps != 0 || replay_.size() != 0) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "agent: P is trained before the first step (its training shares memory "
                         "with the learning's)");
  }
  RLS_RETURN_IF_ERROR(potential_trainer_.train(p_, demo_frames_, demo_starts_, demo_actions_, count,
                                               streams_[kPotentialStream], scratch_, scratch_bytes_,
                                               report));
  potential_trained_ = true;
  // P's training overlaid the optimiser's state: zero it again, as initialise() left it.
  optimizer_.reset();
  if (config_.init_q_from_p) {
    RLS_RETURN_IF_ERROR(q_.copy_parameters_from(p_));
    RLS_RETURN_IF_ERROR(q_target_.copy_parameters_from(p_));
  }
  return Status::Ok();
}

Status Agent::max_potential(const uint8_t* const* frames, float* value) {
  float values[16];
  RLS_RETURN_IF_ERROR(p_.forward(frames, 1, values, scratch_, scratch_bytes_));
  *value = values[first_argmax(values, config_.actions)];
  return Status::Ok();
}

Status Agent::store_observation(bool episode_start, uint32_t* slot) {
  bool is_new = false;
  uint32_t frame_slot = Replay::kNoSlot;
  RLS_RETURN_IF_ERROR(replay_.acquire_frame(observation_, &frame_slot, &is_new));
  *slot = frame_slot;
  const int history = config_.history;
  if (history > 1) {
    // The state before this one is the pinned current stack: drop its oldest frame.
    uint32_t frames[kMaxReplayHistory];
    for (int i = 0; i < history - 1; ++i) {
      frames[i] = episode_start || current_slot_ == Replay::kNoSlot
                      ? frame_slot
                      : replay_.stack(current_slot_)[i + 1];
    }
    frames[history - 1] = frame_slot;
    const Status stored = replay_.acquire_stack(frames, slot, &is_new);
    replay_.release_frame(frame_slot);  // the stack holds it now
    RLS_RETURN_IF_ERROR(stored);
  }
  // A slot reused for another state must not keep the old state's target value.
  if (is_new && target_stamp_ != nullptr) target_stamp_[*slot] = 0;
  // P is frozen, so its value for a state is computed once, when the state is first stored.
  if (is_new && config_.shaping && potential_trained_) {
    const uint8_t* frames[kMaxReplayHistory];
    replay_.state_frames(*slot, frames);
    float potential = 0.0f;
    RLS_RETURN_IF_ERROR(max_potential(frames, &potential));
    replay_.set_potential(*slot, potential);
  }
  return Status::Ok();
}

float Agent::epsilon() const {
  if (counters_.env_steps < config_.replay_start) return config_.epsilon_start;
  const double progress = static_cast<double>(counters_.env_steps - config_.replay_start) /
                          static_cast<double>(config_.epsilon_decay_steps);
  if (progress >= 1.0) return config_.epsilon_end;
  return static_cast<float>(config_.epsilon_start +
                            (config_.epsilon_end - config_.epsilon_start) * progress);
}

Status Agent::greedy_action(const uint8_t* const* frames, int* action) {
  float values[16];
  RLS_RETURN_IF_ERROR(q_.forward_one(frames, values, scratch_, scratch_bytes_));
  *action = first_argmax(values, config_.actions);
  return Status::Ok();
}

Status Agent::begin_episode(Environment& env) {
  end_episode();
  env.reset();
  env.observe(observation_);
  return store_observation(true, &current_slot_);
}

void Agent::end_episode() {
  if (current_slot_ != Replay::kNoSlot) replay_.release_state(current_slot_);
  current_slot_ = Replay::kNoSlot;
}

Status Agent::train_step(Environment& env, bool force_terminal, bool* episode_ended) {
  if (config_.shaping && !potential_trained_) {
    // The reference code shapes with an untrained P; refusing keeps that defect out.
    return Status::Error(StatusCode::kFailedPrecondition,
                         "agent: shaping is on but P has not been trained");
  }
  if (current_slot_ == Replay::kNoSlot) RLS_RETURN_IF_ERROR(begin_episode(env));
  // Draw the exploration coin every step so the stream advances the same way whatever Q says.
  Rng& explore = streams_[kExploreStream];
  const bool random_action = explore.uniform_float() < epsilon();
  int action = 0;
  if (random_action) {
    action = static_cast<int>(explore.uniform_below(static_cast<uint32_t>(config_.actions)));
  } else {
    const uint8_t* frames[kMaxReplayHistory];
    replay_.state_frames(current_slot_, frames);
    RLS_RETURN_IF_ERROR(greedy_action(frames, &action));
  }
  const StepResult result = env.step(action);
  ++counters_.env_steps;
  env.observe(observation_);
  uint32_t next_slot = Replay::kNoSlot;
  RLS_RETURN_IF_ERROR(store_observation(false, &next_slot));
  const bool terminal = result.terminal || force_terminal;
  const float reward =
      result.reward > 1.0f ? 1.0f : (result.reward < -1.0f ? -1.0f : result.reward);
  replay_.add(current_slot_, action, reward, terminal, next_slot);
  replay_.release_state(current_slot_);
  current_slot_ = next_slot;
  *episode_ended = terminal;
  if (terminal) {
    end_episode();
    ++counters_.episodes;
  }
  if (replay_.size() >= config_.replay_start && counters_.env_steps % config_.train_every == 0) {
    GradientStepStats stats;
    RLS_RETURN_IF_ERROR(gradient_step(&stats));
  }
  return Status::Ok();
}

Status Agent::gradient_step(GradientStepStats* stats) {
  const int batch = config_.batch;
  const int actions = config_.actions;
  RLS_RETURN_IF_ERROR(replay_.sample(batch, streams_[kSampleStream], batch_));
  RLS_RETURN_IF_ERROR(target_maxima());
  const float gamma = config_.gamma;
  for (int b = 0; b < batch; ++b) {
    float target = batch_->rewards[b];
    if (!batch_->terminals[b]) {
      target += gamma * row_max_[b];
      if (config_.shaping) target += gamma * batch_->next_potentials[b] - batch_->potentials[b];
    }
    targets_[b] = target;
  }
  int distinct = batch;
  RLS_RETURN_IF_ERROR(online_forward(&distinct));
  float loss_sum = 0;
  float half_squared_sum = 0;
  RLS_RETURN_IF_ERROR(kernels::f32_huber_td(batch, actions, q_values_, batch_->actions, targets_,
                                            config_.huber_delta, grad_q_, &loss_sum,
                                            &half_squared_sum));
  const float* output_gradient = grad_q_;
  if (distinct < batch) {
    // dQ of a distinct frame: its items' rows summed in item order (the first one copied, so a
    // frame seen once passes its row on unchanged, signed zeros included).
    bool seen[TransitionBatch::kMaxBatch] = {};
    for (int b = 0; b < batch; ++b) {
      const int d = item_distinct_[b];
      float* dst = distinct_values_ + static_cast<size_t>(d) * actions;
      const float* src = grad_q_ + static_cast<size_t>(b) * actions;
      for (int a = 0; a < actions; ++a)
        dst[a] = seen[d] ? dst[a] + src[a] : src[a];
      seen[d] = true;
    }
    output_gradient = distinct_values_;
  }
  // The optimiser updates each layer as soon as backward is done with it, while the layer's
  // gradients are still in cache: the same update as one step() after backward, bit for bit.
  struct Update {
    Optimizer* optimizer;
    float* parameters;
    const float* gradients;
    static Status apply(void* context, size_t offset, size_t count) {
      const Update& u = *static_cast<const Update*>(context);
      return u.optimizer->update(u.parameters, u.gradients, offset, count);
    }
  };
  Update layer_update{&optimizer_, q_.parameters(), q_.gradients()};
  const Network::GradientsReady ready{Update::apply, &layer_update};
  RLS_RETURN_IF_ERROR(optimizer_.begin_step());
  RLS_RETURN_IF_ERROR(q_.backward(output_gradient, scratch_, scratch_bytes_, &ready));
  ++counters_.grad_steps;
  counters_.loss_accumulator += loss_sum;
  ++counters_.loss_count;

  const bool update = config_.target_update == TargetUpdate::kStatic
                          ? counters_.grad_steps % config_.target_period == 0
                          : adaptive_update_due(config_.adaptive_rule, config_.adaptive_threshold,
                                                loss_sum, half_squared_sum, batch);
  if (update) {
    RLS_RETURN_IF_ERROR(q_target_.copy_parameters_from(q_));
    ++counters_.target_updates;
  }
  if (stats != nullptr) {
    stats->loss_sum = loss_sum;
    stats->half_squared_sum = half_squared_sum;
    stats->target_updated = update;
  }
  return Status::Ok();
}

Status Agent::online_forward(int* distinct) {
  const int batch = batch_->size;
  const int actions = config_.actions;
  if (slot_to_distinct_ == nullptr) {
    *distinct = batch;
    return q_.forward(batch_->frames, batch, q_values_, scratch_, scratch_bytes_);
  }
  const int history = config_.history;
  int count = 0;
  for (int b = 0; b < batch; ++b) {
    int32_t& index = slot_to_distinct_[batch_->frame_slots[b]];
    if (index < 0) {
      index = count;
      for (int c = 0; c < history; ++c)
        distinct_frames_[count * history + c] = batch_->frames[b * history + c];
      ++count;
    }
    item_distinct_[b] = index;
  }
  for (int b = 0; b < batch; ++b)
    slot_to_distinct_[batch_->frame_slots[b]] = -1;
  *distinct = count;
  if (count == batch) {
    // No repeats: distinct_frames_ is batch_->frames, in order.
    return q_.forward(batch_->frames, batch, q_values_, scratch_, scratch_bytes_);
  }
  RLS_RETURN_IF_ERROR(
      q_.forward(distinct_frames_, count, distinct_values_, scratch_, scratch_bytes_));
  for (int b = 0; b < batch; ++b) {
    std::memcpy(q_values_ + static_cast<size_t>(b) * actions,
                distinct_values_ + static_cast<size_t>(item_distinct_[b]) * actions,
                static_cast<size_t>(actions) * sizeof(float));
  }
  return Status::Ok();
}

Status Agent::target_maxima() {
  const int batch = batch_->size;
  const int actions = config_.actions;
  if (target_stamp_ == nullptr) {
    RLS_RETURN_IF_ERROR(
        q_target_.forward(batch_->next_frames, batch, next_q_values_, scratch_, scratch_bytes_));
    return kernels::f32_row_max_argmax(batch, actions, next_q_values_, row_max_, nullptr);
  }
  const uint64_t generation = q_target_.generation();
  int pending = 0;
  for (int b = 0; b < batch; ++b) {
    if (batch_->terminals[b]) continue;
    const uint32_t slot = batch_->next_frame_slots[b];
    if (target_stamp_[slot] == generation) continue;  // cached, or queued by an earlier b
    target_stamp_[slot] = generation;
    pending_slots_[pending] = slot;
    for (int c = 0; c < config_.history; ++c)
      pending_frames_[pending * config_.history + c] = batch_->next_frames[b * config_.history + c];
    ++pending;
  }
  if (pending > 0) {
    RLS_RETURN_IF_ERROR(
        q_target_.forward(pending_frames_, pending, next_q_values_, scratch_, scratch_bytes_));
    RLS_RETURN_IF_ERROR(
        kernels::f32_row_max_argmax(pending, actions, next_q_values_, row_max_, nullptr));
    for (int i = 0; i < pending; ++i)
      target_max_[pending_slots_[i]] = row_max_[i];
  }
  for (int b = 0; b < batch; ++b) {
    row_max_[b] = batch_->terminals[b] ? 0.0f : target_max_[batch_->next_frame_slots[b]];
  }
  return Status::Ok();
}

Status Agent::test_session(Environment& env, int max_steps, bool* success, int* steps_taken) {
  end_episode();
  env.reset();
  *success = false;
  int steps = 0;
  const int history = config_.history;
  while (steps < max_steps) {
    const uint8_t* frames[kMaxReplayHistory] = {observation_};
    if (history == 1) {
      env.observe(observation_);
    } else if (steps == 0) {
      env.observe(test_frames_);
      for (int c = 0; c < history; ++c) {
        if (c > 0) std::memcpy(test_frames_ + c * kFrameBytes, test_frames_, kFrameBytes);
        test_order_[c] = test_frames_ + c * kFrameBytes;
      }
    } else {
      // The oldest frame's buffer takes the new one: the history moves by pointers.
      uint8_t* oldest = test_order_[0];
      for (int c = 0; c + 1 < history; ++c)
        test_order_[c] = test_order_[c + 1];
      env.observe(oldest);
      test_order_[history - 1] = oldest;
    }
    if (history > 1) {
      for (int c = 0; c < history; ++c)
        frames[c] = test_order_[c];
    }
    int action = 0;
    RLS_RETURN_IF_ERROR(greedy_action(frames, &action));
    const StepResult result = env.step(action);
    ++steps;
    if (result.terminal) {
      *success = result.reward > 0.0f;
      break;
    }
  }
  if (steps_taken != nullptr) *steps_taken = steps;
  return Status::Ok();
}

}  // namespace rls::models
