#include "env/external_environment.h"

#include <cstring>

#include "runtime/block_list.h"

namespace rls {

using external::Hello;
using external::Kind;

namespace {

constexpr int kProbeGraceMs = 2000;

// The hello exchange on a started program: the request, the head, then the rest or its error text.
Status ask_hello(ChildProcess& child, int timeout_ms, Hello* hello) {
  uint8_t request[external::kHelloRequestBytes];
  uint8_t reply[external::kErrorReplyBytes];
  static_assert(external::kErrorReplyBytes >= external::kHelloReplyBytes, "reply buffer");
  const Hello none;
  external::write_request(Kind::kHello, external::kProtocolVersion, nullptr, none, request);
  RLS_RETURN_IF_ERROR(child.write_all(request, sizeof request, timeout_ms));
  RLS_RETURN_IF_ERROR(child.read_exact(reply, external::kHeadBytes, timeout_ms));
  Kind kind = Kind::kHello;
  RLS_RETURN_IF_ERROR(external::read_reply_head(reply, Kind::kHello, &kind));
  const size_t size =
      kind == Kind::kError ? external::kErrorReplyBytes : external::kHelloReplyBytes;
  RLS_RETURN_IF_ERROR(
      child.read_exact(reply + external::kHeadBytes, size - external::kHeadBytes, timeout_ms));
  if (kind == Kind::kError) {
    char text[external::kErrorTextBytes];
    external::read_error_text(reply, text, sizeof text);
    return Status::Error(StatusCode::kFailedPrecondition, "it says: %s", text);
  }
  return external::read_hello(reply, hello);
}

void list_blocks(const Hello& hello, BlockList& blocks, uint8_t** request, uint8_t** reply,
                 uint8_t** frame) {
  blocks.add("request", external::max_request_bytes(hello), request);
  blocks.add("reply", external::max_reply_bytes(hello), reply);
  blocks.add("frame", kFrameBytes, frame);
}

}  // namespace

Status ExternalEnvironment::probe(char* const* argv, int timeout_ms, Hello* hello) {
  ChildProcess child;
  RLS_RETURN_IF_ERROR(child.start(argv));
  Status status = ask_hello(child, timeout_ms, hello);
  if (status.ok()) {
    uint8_t close[external::kHeadBytes];
    external::write_head(Kind::kClose, close);
    // A program that exits at once on close is fine; whether this write lands does not matter.
    static_cast<void>(child.write_all(close, sizeof close, timeout_ms));
  }
  // A program that failed its hello is not waited for.
  child.stop(status.ok() ? kProbeGraceMs : 0);
  if (!status.ok()) {
    return Status::Error(status.code(), "hello: %s", status.message());
  }
  return Status::Ok();
}

void ExternalEnvironment::plan(const Hello& hello, Plan& plan) {
  uint8_t* unused[3];
  BlockList blocks("external");
  list_blocks(hello, blocks, &unused[0], &unused[1], &unused[2]);
  blocks.plan(plan);
}

Status ExternalEnvironment::bind(const Hello& hello, Arena& arena) {
  if (frame_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "external: bound twice");
  }
  hello_ = hello;
  BlockList blocks("external");
  list_blocks(hello, blocks, &request_, &reply_, &frame_);
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  std::memset(frame_, 0, kFrameBytes);
  return Status::Ok();
}

Status ExternalEnvironment::start(char* const* argv, int timeout_ms) {
  if (frame_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "external: start before bind");
  }
  timeout_ms_ = timeout_ms;
  Status status = child_.start(argv);
  Hello said;
  if (status.ok()) status = ask_hello(child_, timeout_ms, &said);
  if (status.ok() && said != hello_) {
    status = Status::Error(
        StatusCode::kFailedPrecondition,
        "its hello changed since it was first asked: %u actions, %u states, flags %u, %u state "
        "bytes, %u teacher steps, where it said %u, %u, %u, %u, %u",
        said.actions, said.states, said.flags, said.state_bytes, said.teacher_steps, hello_.actions,
        hello_.states, hello_.flags, hello_.state_bytes, hello_.teacher_steps);
  }
  if (!status.ok()) {
    child_.stop(0);
    return Status::Error(status.code(), "hello: %s", status.message());
  }
  started_ = true;
  return Status::Ok();
}

void ExternalEnvironment::stop() {
  if (!started_) return;
  started_ = false;
  if (fault_.ok() && child_.running()) {
    // Not the planned request block: the arena may be gone already when the owner is destroyed.
    uint8_t close[external::kHeadBytes];
    external::write_head(Kind::kClose, close);
    // The program may already be on its way out; stop() below ends it either way.
    static_cast<void>(child_.write_all(close, sizeof close, timeout_ms_));
  }
  child_.stop(fault_.ok() ? kStopGraceMs : 0);
}

void ExternalEnvironment::record_fault(Kind kind, const Status& status) {
  if (!fault_.ok()) return;
  fault_ =
      Status::Error(status.code(), "%s (request %d after %d steps of the episode): %s",
                    external::kind_name(kind), static_cast<int>(kind), steps_, status.message());
  if (stop_flag_ != nullptr) *stop_flag_ = 1;
}

Status ExternalEnvironment::exchange(Kind kind, uint32_t argument, const uint8_t* state) {
  if (!fault_.ok()) return fault_;
  if (!started_) {
    return Status::Error(StatusCode::kFailedPrecondition, "external: not started");
  }
  const size_t sent = external::write_request(kind, argument, state, hello_, request_);
  Status status = child_.write_all(request_, sent, timeout_ms_);
  // The reply asked for in one read where it has come whole (a step's 7 KB with its head); an
  // error reply, whose size only its head tells, is read on from there.
  size_t came = 0;
  if (status.ok()) {
    status = child_.read_at_least(reply_, external::kHeadBytes, external::reply_bytes(kind, hello_),
                                  timeout_ms_, &came);
  }
  Kind got = kind;
  if (status.ok()) status = external::read_reply_head(reply_, kind, &got);
  if (status.ok()) {
    const size_t size = external::reply_bytes(got, hello_);
    status = child_.read_exact(reply_ + external::kHeadBytes, size - external::kHeadBytes,
                               timeout_ms_, came - external::kHeadBytes);
  }
  if (status.ok() && got == Kind::kError) {
    char text[external::kErrorTextBytes];
    external::read_error_text(reply_, text, sizeof text);
    status = Status::Error(StatusCode::kFailedPrecondition, "it says: %s", text);
  }
  return status;
}

void ExternalEnvironment::reset() {
  Status status = exchange(Kind::kReset, 0, nullptr);
  steps_ = 0;
  if (status.ok()) {
    std::memcpy(frame_, reply_ + external::kResetFrameOffset, kFrameBytes);
  } else {
    record_fault(Kind::kReset, status);
    std::memset(frame_, 0, kFrameBytes);
  }
}

StepResult ExternalEnvironment::step(int action) {
  StepResult result = {0.0f, true};
  Status status = fault_;
  if (status.ok() && (action < 0 || action >= action_count())) {
    status = Status::Error(StatusCode::kOutOfRange, "action %d outside 0..%d", action,
                           action_count() - 1);
  }
  if (status.ok()) status = exchange(Kind::kStep, static_cast<uint32_t>(action), nullptr);
  if (status.ok()) status = external::read_step_reply(reply_, &result.reward, &result.terminal);
  if (status.ok()) {
    std::memcpy(frame_, reply_ + external::kStepFrameOffset, kFrameBytes);
    ++steps_;
    return result;
  }
  record_fault(Kind::kStep, status);
  std::memset(frame_, 0, kFrameBytes);
  return StepResult{0.0f, true};
}

void ExternalEnvironment::observe(uint8_t* frame) const {
  std::memcpy(frame, frame_, kFrameBytes);
}

Status ExternalEnvironment::teacher_action(int* action) {
  *action = -1;
  if (!hello_.has_teacher()) {
    return Status::Error(StatusCode::kFailedPrecondition, "its hello says it has no teacher");
  }
  Status status = exchange(Kind::kTeacher, 0, nullptr);
  if (status.ok()) status = external::read_teacher_reply(reply_, hello_.actions, action);
  if (!status.ok()) record_fault(Kind::kTeacher, status);
  return fault_.ok() ? status : fault_;
}

int64_t ExternalEnvironment::save_state() const {
  if (!restores_state() || !fault_.ok()) return 0;
  // Saving changes nothing rlshape can see; only the pipe and the reply buffer are written.
  auto* self = const_cast<ExternalEnvironment*>(this);
  const Status status = self->exchange(Kind::kSave, 0, nullptr);
  if (!status.ok()) {
    self->record_fault(Kind::kSave, status);
    return 0;
  }
  uint64_t value = 0;
  for (uint32_t i = 0; i < hello_.state_bytes; ++i)
    value |= static_cast<uint64_t>(reply_[external::kHeadBytes + i]) << (8 * i);
  return static_cast<int64_t>(value);
}

Status ExternalEnvironment::restore_state(int64_t state) {
  if (!restores_state()) {
    return Status::Error(StatusCode::kUnimplemented,
                         "external: the program cannot restore its state (hello: flags %u, %u "
                         "state bytes)",
                         hello_.flags, hello_.state_bytes);
  }
  uint8_t bytes[sizeof(int64_t)];
  for (uint32_t i = 0; i < sizeof bytes; ++i)
    bytes[i] = static_cast<uint8_t>(static_cast<uint64_t>(state) >> (8 * i));
  Status status = exchange(Kind::kRestore, 0, bytes);
  // No frame comes back: the agent resumes from the frame its checkpoint holds, and the next
  // step's reply brings the program's.
  if (status.ok()) return Status::Ok();
  record_fault(Kind::kRestore, status);
  return fault_;
}

}  // namespace rls
