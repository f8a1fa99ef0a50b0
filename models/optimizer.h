// Optimisers that update a parameter block in place from its gradient block. Each plans its state
// (one or two floats per parameter) and carves it from the arena; the state is what a checkpoint
// saves.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls::models {

enum class OptimizerKind : uint8_t { kCentredRmsProp = 0, kNesterovSgd = 1, kAdam = 2 };

struct OptimizerConfig {
  OptimizerKind kind = OptimizerKind::kCentredRmsProp;
  float learning_rate = 0.00025f;
  float rho = 0.95f;      // RMSProp decay
  float epsilon = 0.01f;  // RMSProp: added inside the sqrt, as DeepMind's centred variant does
  float momentum = 0.9f;  // Nesterov SGD
  float beta1 = 0.9f;     // Adam
  float beta2 = 0.999f;   // Adam
  float adam_epsilon = 1e-8f;
};

OptimizerConfig centred_rmsprop_defaults();  // lr 0.00025, rho 0.95, eps 0.01
OptimizerConfig nesterov_sgd_defaults();     // lr 0.01, momentum 0.9
OptimizerConfig adam_defaults();             // lr 0.0001, betas 0.9/0.999, eps 1e-8

class Optimizer {
 public:
  static void plan(const OptimizerConfig& config, size_t parameter_count, const char* prefix,
                   Plan& plan);
  Status bind(const OptimizerConfig& config, size_t parameter_count, const char* prefix,
              Arena& arena);
  // Zeroes the state (and the step count).
  void reset();
  // One update: parameters -= f(gradients, state).
  Status step(float* parameters, const float* gradients);
  // The same update in pieces, for a caller that has some gradients before others (the backward
  // pass, layer by layer): begin_step() once, then update() on disjoint ranges that together cover
  // every parameter. Every rule is elementwise, so the result is step()'s bit for bit.
  Status begin_step();
  Status update(float* parameters, const float* gradients, size_t begin, size_t count);

  // The state words a checkpoint saves: state_count() floats at state(), plus step_count().
  float* state() { return state_; }
  const float* state() const { return state_; }
  size_t state_count() const;
  uint64_t step_count() const { return steps_; }
  void set_step_count(uint64_t steps) { steps_ = steps; }
  const OptimizerConfig& config() const { return config_; }

 private:
  // The blocks plan() and bind() both walk, each carved into the member it names.
  void list_blocks(const OptimizerConfig& config, size_t parameter_count, BlockList& blocks);

  OptimizerConfig config_;
  size_t count_ = 0;
  float* state_ = nullptr;  // kind-dependent: [g, g^2] averages, velocity, or [m, v]
  uint64_t steps_ = 0;
};

}  // namespace rls::models
