// ExternalEnvironment: a task simulated by another program, spoken to over its stdin and stdout by
// the protocol of docs/PROTOCOL.md (env/external_protocol.h), as the Environment the agent in
// models/ drives unchanged. Host only (rls_env_host). Its message buffers and the current frame are
// planned blocks bound at startup, so stepping allocates nothing.
//
// Environment's calls cannot return a Status, so a failure (the program exited, hung past the
// time-out, sent a malformed reply) is kept: fault() holds the first one, every later call returns
// at once without talking to the program (a step is terminal with reward 0, the frame black), and
// an optional stop flag is raised so the training loop ends its epoch at the next step. The caller
// checks fault() before it trusts what the epoch did.
#pragma once

#include <csignal>
#include <cstdint>

#include "env/external_protocol.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/host/child_process.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

class ExternalEnvironment final : public Environment {
 public:
  // The grace period a program has to exit after its stdin closes before it is killed.
  static constexpr int kStopGraceMs = 2000;

  ExternalEnvironment() = default;
  ~ExternalEnvironment() { stop(); }
  ExternalEnvironment(const ExternalEnvironment&) = delete;
  ExternalEnvironment& operator=(const ExternalEnvironment&) = delete;

  // Starts the program, asks its hello and closes it again: what a command needs to know (actions,
  // states, teacher) before it can plan. Uses no arena.
  static Status probe(char* const* argv, int timeout_ms, external::Hello* hello);

  // The blocks bind() carves for a session with `hello`: the request, the reply, the frame.
  static void plan(const external::Hello& hello, Plan& plan);
  Status bind(const external::Hello& hello, Arena& arena);
  // Starts the program and checks that its hello is the planned one (a program whose hello changes
  // between starts, say another action count, is refused naming both).
  Status start(char* const* argv, int timeout_ms);
  // Sends close and stops the program (closes its stdin, a grace period, then kills it).
  void stop();

  const external::Hello& hello() const { return hello_; }
  const Status& fault() const { return fault_; }
  // Raised (set to 1) when a fault happens; may be null.
  void set_stop_flag(volatile std::sig_atomic_t* flag) { stop_flag_ = flag; }
  // Whether a checkpoint's one integer can hold and put back the program's state.
  bool restores_state() const {
    return hello_.can_save_state() && hello_.state_bytes <= sizeof(int64_t);
  }

  // The teacher's action in the current state: 0..actions-1, or -1 where it has none.
  Status teacher_action(int* action);

  int action_count() const override { return static_cast<int>(hello_.actions); }
  void reset() override;
  StepResult step(int action) override;
  void observe(uint8_t* frame) const override;
  // Steps since the last reset (the program's states have no numbers rlshape knows).
  int32_t state_id() const override { return steps_; }
  // The program's saved state, little-endian in the integer (restores_state()); 0 otherwise.
  int64_t save_state() const override;
  // kUnimplemented when the state cannot be put back (the caller restarts the episode).
  Status restore_state(int64_t state) override;

 private:
  // One request and its whole reply (reply_bytes(kind)) in reply_; an error reply becomes the
  // program's own message.
  Status exchange(external::Kind kind, uint32_t argument, const uint8_t* state);
  // Keeps the first failure and raises the stop flag.
  void record_fault(external::Kind kind, const Status& status);

  external::Hello hello_;
  int timeout_ms_ = 0;
  ChildProcess child_;
  uint8_t* request_ = nullptr;
  uint8_t* reply_ = nullptr;
  uint8_t* frame_ = nullptr;
  int32_t steps_ = 0;
  Status fault_;
  volatile std::sig_atomic_t* stop_flag_ = nullptr;
  bool started_ = false;
};

}  // namespace rls
