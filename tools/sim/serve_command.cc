// rlshape-sim serve: a built-in task (grid, maze, first-person) served over the external-simulator
// protocol (docs/PROTOCOL.md) on stdin and stdout, teacher and save/restore included, so that
// `--task external --env-cmd "rlshape-sim serve --task grid --grid 5"` trains on the same task as
// `--task grid --grid 5`, and so that the protocol's client is tested by tasks whose answers are
// known. stdout carries the protocol alone; messages go to stderr. It ends after close or at the
// end of its stdin (exit 0), or after a request it cannot read (exit 2, an error reply sent first
// when one still fits).
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "env/external_protocol.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim serve";
// The built-in tasks' state (Environment::save_state) as 8 little-endian bytes.
constexpr uint32_t kStateBytes = 8;

// The requests as they come: one read() takes what the pipe holds (a whole request, as the client
// asks one at a time) and the messages are taken from it, not a read for the head and another for
// the rest.
class Input {
 public:
  // false at the end of the input (before any byte of the message, *clean).
  bool read_all(uint8_t* bytes, size_t size, bool* clean) {
    size_t done = 0;
    *clean = false;
    while (done < size) {
      if (start_ == end_) {
        start_ = end_ = 0;
        const ssize_t n = ::read(STDIN_FILENO, data_, sizeof data_);
        if (n > 0) {
          end_ = static_cast<size_t>(n);
        } else if (n == 0) {
          *clean = done == 0;
          return false;
        } else if (errno != EINTR) {
          return false;
        }
        continue;
      }
      const size_t take = std::min(size - done, end_ - start_);
      std::memcpy(bytes + done, data_ + start_, take);
      start_ += take;
      done += take;
    }
    return true;
  }

 private:
  uint8_t data_[256];
  size_t start_ = 0;
  size_t end_ = 0;
};

bool write_all(const uint8_t* bytes, size_t size) {
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(STDOUT_FILENO, bytes + done, size - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
    } else if (n < 0 && errno != EINTR) {
      return false;
    }
  }
  return true;
}

external::Hello task_hello(Task& task) {
  external::Hello hello;
  hello.actions = static_cast<uint32_t>(task.action_count());
  hello.flags = external::kHasTeacher | external::kCanSaveState;
  hello.state_bytes = kStateBytes;
  hello.states = static_cast<uint32_t>(task.state_count());
  hello.teacher_steps = static_cast<uint32_t>(task.route_length());
  return hello;
}

// Answers requests until close or the end of the input; the exit code.
int serve(Task& task) {
  const external::Hello hello = task_hello(task);
  Environment& env = task.environment();
  uint8_t request[external::kHeadBytes + kStateBytes];
  std::vector<uint8_t> reply(external::max_reply_bytes(hello));
  std::vector<uint8_t> frame(kFrameBytes);
  bool said_hello = false;
  Input input;
  for (;;) {
    bool clean = false;
    if (!input.read_all(request, external::kHeadBytes, &clean)) {
      if (clean) return 0;
      std::fprintf(stderr, "%s: its input ended inside a request\n", kCommand);
      return 2;
    }
    external::Kind kind = external::Kind::kHello;
    Status status = external::read_request_head(request, &kind);
    const size_t size = status.ok() ? external::request_bytes(kind, hello) : 0;
    if (status.ok() && size > external::kHeadBytes &&
        !input.read_all(request + external::kHeadBytes, size - external::kHeadBytes, &clean)) {
      std::fprintf(stderr, "%s: its input ended inside a %s request\n", kCommand,
                   external::kind_name(kind));
      return 2;
    }
    if (status.ok() && !said_hello && kind != external::Kind::kHello) {
      status = Status::Error(StatusCode::kFailedPrecondition, "%s before hello",
                             external::kind_name(kind));
    }
    size_t length = 0;
    if (status.ok()) {
      switch (kind) {
        case external::Kind::kHello: {
          const uint32_t version = external::read_u32(request + external::kHeadBytes);
          if (version != external::kProtocolVersion) {
            status = Status::Error(StatusCode::kInvalidArgument,
                                   "protocol version %u asked, this server speaks %u", version,
                                   external::kProtocolVersion);
            break;
          }
          said_hello = true;
          length = external::write_hello(hello, reply.data());
          break;
        }
        case external::Kind::kReset:
          env.reset();
          env.observe(frame.data());
          length = external::write_reset_reply(frame.data(), reply.data());
          break;
        case external::Kind::kStep: {
          const uint32_t action = external::read_u32(request + external::kHeadBytes);
          if (action >= hello.actions) {
            status = Status::Error(StatusCode::kOutOfRange, "action %u outside 0..%u", action,
                                   hello.actions - 1);
            break;
          }
          const StepResult result = env.step(static_cast<int>(action));
          env.observe(frame.data());
          length = external::write_step_reply(result.reward, result.terminal, frame.data(),
                                              reply.data());
          break;
        }
        case external::Kind::kTeacher:
          length = external::write_teacher_reply(task.teacher_action(), reply.data());
          break;
        case external::Kind::kSave: {
          const uint64_t state = static_cast<uint64_t>(env.save_state());
          length = external::write_head(external::Kind::kSave, reply.data());
          for (uint32_t i = 0; i < kStateBytes; ++i)
            reply[length++] = static_cast<uint8_t>(state >> (8 * i));
          break;
        }
        case external::Kind::kRestore: {
          uint64_t state = 0;
          for (uint32_t i = 0; i < kStateBytes; ++i)
            state |= static_cast<uint64_t>(request[external::kHeadBytes + i]) << (8 * i);
          status = env.restore_state(static_cast<int64_t>(state));
          if (status.ok()) length = external::write_head(external::Kind::kRestore, reply.data());
          break;
        }
        case external::Kind::kClose:
          return 0;
        case external::Kind::kError:
          break;
      }
    }
    if (!status.ok()) {
      // The client stops at an error reply; so does the server, after saying why.
      std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
      length = external::write_error_reply(status.message(), reply.data());
      static_cast<void>(write_all(reply.data(), length));
      return 2;
    }
    if (!write_all(reply.data(), length)) return 1;
  }
}

}  // namespace

int serve_main(int argc, char** argv) {
  Flags flags(kCommand, task_flag_specs());
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    const std::string usage = "rlshape-sim serve [--task " + chosen_state_task_choices() +
                              "] [--grid N | --map FILE|NAME]";
    flags.print_help(stdout, usage.c_str(),
                     "Serves a built-in task over the external-simulator protocol "
                     "(docs/PROTOCOL.md) on stdin and stdout, with its teacher and save/restore: "
                     "the program --task external --env-cmd starts.");
    std::printf("\n%s", builtin_map_help().c_str());
    return 0;
  }
  // Refused before the flags are read: reading them would start the program.
  // A task whose states cannot be chosen is another program's: serve cannot save and restore it.
  const TaskDescriptor* client = find_task(flags.text("task", "grid"));
  if (client != nullptr && !client->states_can_be_chosen) {
    std::string served;
    std::vector<const char*> names;
    for (const TaskDescriptor* t : task_list()) {
      if (t->states_can_be_chosen) names.push_back(t->name);
    }
    for (size_t i = 0; i < names.size(); ++i)
      served += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
    std::fprintf(stderr, "%s: --task %s is a client; serve serves %s\n", kCommand, client->name,
                 served.c_str());
    return 2;
  }
  TaskChoice choice;
  if (!read_task_choice(flags, &choice)) return 2;
  auto task = std::make_unique<Task>();
  Status status = task->create(choice);
  Plan plan;
  if (status.ok()) {
    task->plan(plan);
    status = plan.status();
  }
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  if (status.ok()) status = task->bind(arena);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }
  return serve(*task);
}

}  // namespace rls::tools::sim
