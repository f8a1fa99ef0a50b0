// The three update rules, each one pass over the parameters.
//
// Centred RMSProp puts epsilon INSIDE the square root, param -= lr * grad / sqrt(g2 - g^2 + eps):
// that is what DeepMind's Lua DQN does (NeuralQLearner.lua: tmp = sqrt(g2 - g^2 + 0.01)) and what
// the paper's reference code inherits through deep_q_rl's deepmind_rmsprop
// (T.sqrt(acc_rms_new - acc_grad_new**2 + epsilon)). PyTorch's RMSprop(centered=True) instead adds
// eps after the root. With eps = 0.01 the two differ tenfold where the gradient variance is small:
// the denominator is floored at sqrt(0.01) = 0.1 here, at 0.01 in PyTorch, so PyTorch's variant
// takes steps up to 10x larger on rarely-changing weights. The reference's learning rate 0.00025
// was tuned with the floor, hence the DeepMind form.
//
// Nesterov momentum is Lasagne's apply_nesterov_momentum over sgd: v = mu*v - lr*grad;
// param += mu*v - lr*grad (with the new v).
//
// Adam is Kingma & Ba's Algorithm 1 with bias correction (as PyTorch): m_hat = m/(1-b1^t),
// v_hat = v/(1-b2^t), param -= lr * m_hat / (sqrt(v_hat) + eps). Lasagne folds the corrections
// into the step size and leaves eps uncorrected, which differs only in how eps is scaled.
#include "models/optimizer.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "kernels/elementwise.h"

namespace rls::models {
namespace {

size_t state_words(OptimizerKind kind, size_t count) {
  switch (kind) {
    case OptimizerKind::kCentredRmsProp:
      return 2 * count;  // [g averages][g^2 averages]
    case OptimizerKind::kNesterovSgd:
      return count;  // velocity
    case OptimizerKind::kAdam:
      return 2 * count;  // [m][v]
  }
  return 0;
}

bool known_kind(OptimizerKind kind) {
  return kind == OptimizerKind::kCentredRmsProp || kind == OptimizerKind::kNesterovSgd ||
         kind == OptimizerKind::kAdam;
}

Status validate(const OptimizerConfig& config, size_t parameter_count) {
  if (!known_kind(config.kind)) {
    return Status::Error(StatusCode::kInvalidArgument, "optimizer: unknown kind %d",
                         static_cast<int>(config.kind));
  }
  if (parameter_count > SIZE_MAX / (2 * sizeof(float))) {
    return Status::Error(StatusCode::kInvalidArgument, "optimizer: %zu parameters overflow",
                         parameter_count);
  }
  if (!(config.learning_rate > 0.0f) || !std::isfinite(config.learning_rate)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "optimizer: learning rate %g must be finite and > 0",
                         static_cast<double>(config.learning_rate));
  }
  switch (config.kind) {
    case OptimizerKind::kCentredRmsProp:
      if (!(config.rho >= 0.0f && config.rho < 1.0f)) {
        return Status::Error(StatusCode::kInvalidArgument, "optimizer: rho %g not in [0, 1)",
                             static_cast<double>(config.rho));
      }
      // Inside the root, eps is what keeps g2 - g^2 (zero or rounding-negative) from a NaN.
      if (!(config.epsilon > 0.0f)) {
        return Status::Error(StatusCode::kInvalidArgument, "optimizer: epsilon %g must be > 0",
                             static_cast<double>(config.epsilon));
      }
      break;
    case OptimizerKind::kNesterovSgd:
      if (!(config.momentum >= 0.0f && config.momentum < 1.0f)) {
        return Status::Error(StatusCode::kInvalidArgument, "optimizer: momentum %g not in [0, 1)",
                             static_cast<double>(config.momentum));
      }
      break;
    case OptimizerKind::kAdam:
      if (!(config.beta1 >= 0.0f && config.beta1 < 1.0f) ||
          !(config.beta2 >= 0.0f && config.beta2 < 1.0f)) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "optimizer: Adam betas %g, %g not in [0, 1)",
                             static_cast<double>(config.beta1), static_cast<double>(config.beta2));
      }
      if (!(config.adam_epsilon > 0.0f)) {
        return Status::Error(StatusCode::kInvalidArgument, "optimizer: Adam epsilon %g must be > 0",
                             static_cast<double>(config.adam_epsilon));
      }
      break;
  }
  return Status::Ok();
}

void state_name(const char* prefix, char (&name)[48]) {
  std::snprintf(name, sizeof(name), "%s.state", prefix);
}

void nesterov_step(size_t count, float lr, float mu, float* __restrict p,
                   const float* __restrict grad, float* __restrict v) {
  for (size_t i = 0; i < count; ++i) {
    const float step = lr * grad[i];
    const float vi = mu * v[i] - step;
    v[i] = vi;
    p[i] += mu * vi - step;
  }
}

void adam_step(size_t count, float lr, float beta1, float beta2, float epsilon, uint64_t t,
               float* __restrict p, const float* __restrict grad, float* __restrict m,
               float* __restrict v) {
  // The corrections in double: 1 - 0.999^t loses most of its digits in float for small t.
  const double t_double = static_cast<double>(t);
  const float m_scale =
      static_cast<float>(1.0 / (1.0 - std::pow(static_cast<double>(beta1), t_double)));
  const float v_scale =
      static_cast<float>(1.0 / (1.0 - std::pow(static_cast<double>(beta2), t_double)));
  const float one_minus_b1 = 1.0f - beta1;
  const float one_minus_b2 = 1.0f - beta2;
  for (size_t i = 0; i < count; ++i) {
    const float d = grad[i];
    const float mi = beta1 * m[i] + one_minus_b1 * d;
    const float vi = beta2 * v[i] + one_minus_b2 * d * d;
    m[i] = mi;
    v[i] = vi;
    p[i] -= lr * (mi * m_scale) / (std::sqrt(vi * v_scale) + epsilon);
  }
}

}  // namespace

OptimizerConfig centred_rmsprop_defaults() {
  OptimizerConfig config;
  config.kind = OptimizerKind::kCentredRmsProp;
  config.learning_rate = 0.00025f;
  config.rho = 0.95f;
  config.epsilon = 0.01f;
  return config;
}

OptimizerConfig nesterov_sgd_defaults() {
  OptimizerConfig config;
  config.kind = OptimizerKind::kNesterovSgd;
  config.learning_rate = 0.01f;
  config.momentum = 0.9f;
  return config;
}

OptimizerConfig adam_defaults() {
  OptimizerConfig config;
  config.kind = OptimizerKind::kAdam;
  config.learning_rate = 0.0001f;
  config.beta1 = 0.9f;
  config.beta2 = 0.999f;
  config.adam_epsilon = 1e-8f;
  return config;
}

void Optimizer::list_blocks(const OptimizerConfig& config, size_t parameter_count,
                            BlockList& blocks) {
  blocks.add("state", state_words(config.kind, parameter_count), &state_);
}

void Optimizer::plan(const OptimizerConfig& config, size_t parameter_count, const char* prefix,
                     Plan& plan) {
  if (!validate(config, parameter_count).ok()) {
    // A failing block (size overflow) so the plan reports the problem instead of hiding it.
    char name[48];
    state_name(prefix, name);
    plan.add_array(name, SIZE_MAX, 2);
    return;
  }
  // Only the sizes are read: the targets of a sizing object are never written.
  Optimizer sizing;
  BlockList blocks(prefix);
  sizing.list_blocks(config, parameter_count, blocks);
  blocks.plan(plan);
}

Status Optimizer::bind(const OptimizerConfig& config, size_t parameter_count, const char* prefix,
                       Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config, parameter_count));
  if (state_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "optimizer %s: bound twice", prefix);
  }
  BlockList blocks(prefix);
  list_blocks(config, parameter_count, blocks);
  RLS_RETURN_IF_ERROR(blocks.bind(arena));  // a failure leaves state_ null: unbound
  config_ = config;
  count_ = parameter_count;
  reset();
  return Status::Ok();
}

size_t Optimizer::state_count() const {
  return state_words(config_.kind, count_);
}

void Optimizer::reset() {
  if (state_ != nullptr) std::memset(state_, 0, state_count() * sizeof(float));
  steps_ = 0;
}

Status Optimizer::step(float* parameters, const float* gradients) {
  RLS_RETURN_IF_ERROR(begin_step());
  return update(parameters, gradients, 0, count_);
}

Status Optimizer::begin_step() {
  if (state_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "optimizer: step before bind");
  }
  ++steps_;
  return Status::Ok();
}

Status Optimizer::update(float* parameters, const float* gradients, size_t begin, size_t count) {
  if (state_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "optimizer: step before bind");
  }
  if (begin > count_ || count > count_ - begin) {
    return Status::Error(StatusCode::kOutOfRange, "optimizer: range %zu + %zu outside %zu", begin,
                         count, count_);
  }
  if (count == 0) return Status::Ok();
  if (parameters == nullptr || gradients == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "optimizer: null parameters or gradients");
  }
  float* p = parameters + begin;
  const float* g = gradients + begin;
  // The first state array (g, velocity or m), and the second (g^2 or v) where the kind has one.
  float* first = state_ + begin;
  switch (config_.kind) {
    case OptimizerKind::kCentredRmsProp:
      return kernels::f32_centred_rmsprop_step(count, config_.learning_rate, config_.rho,
                                               config_.epsilon, p, g, first,
                                               state_ + count_ + begin);
    case OptimizerKind::kNesterovSgd:
      nesterov_step(count, config_.learning_rate, config_.momentum, p, g, first);
      break;
    case OptimizerKind::kAdam:
      adam_step(count, config_.learning_rate, config_.beta1, config_.beta2, config_.adam_epsilon,
                steps_, p, g, first, state_ + count_ + begin);
      break;
  }
  return Status::Ok();
}

}  // namespace rls::models
