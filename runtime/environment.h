// The task interface the agent in models/ drives. env/ implements it for every task (the grid, the
// top-down maze, the first-person maze); models/ never sees how a state is drawn, only the 84x84
// greyscale frame it is given.
#pragma once

#include <cstdint>

#include "runtime/status.h"

namespace rls {

constexpr int kFrameSide = 84;
constexpr int kFrameBytes = kFrameSide * kFrameSide;

struct StepResult {
  float reward;
  bool terminal;
};

class Environment {
 public:
  virtual int action_count() const = 0;
  // Back to the start state.
  virtual void reset() = 0;
  virtual StepResult step(int action) = 0;
  // Writes the current observation into a caller's kFrameBytes buffer (row-major, 0 = black).
  virtual void observe(uint8_t* frame) const = 0;
  // A small integer that identifies the current state (the grid's cell number); for logs and tests.
  virtual int32_t state_id() const = 0;
  // The task's own state as one integer, so a checkpoint taken mid-episode can put it back.
  virtual int64_t save_state() const { return state_id(); }
  virtual Status restore_state(int64_t state) {
    return Status::Error(StatusCode::kUnimplemented,
                         "environment: cannot restore state %lld (task has no restore)",
                         static_cast<long long>(state));
  }

 protected:
  // Not virtual: nothing is deleted through the interface, and a virtual destructor would pull
  // operator delete into heap-free firmware.
  ~Environment() = default;
};

}  // namespace rls
