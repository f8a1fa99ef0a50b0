// A simulator program for the external task's fault tests: the 5x5 grid (env/grid_nav.h) served
// over docs/PROTOCOL.md, written apart from `rlshape-sim serve`, that misbehaves on request.
//   --exit-at N     exit 3 instead of answering the N-th step (counted over the whole session)
//   --hang-at N     never answer the N-th step
//   --short-at N    write half of the N-th step's reply, then exit 0
//   --garbage-at N  answer the N-th step with a head of kind 09
//   --nan-at N      answer the N-th step with a NaN reward
//   --frame W       say W x W frames in the hello
//   --text          write a line of text instead of a hello
//   --grow FILE     say 4 + (the number in FILE) actions, and add 1 to FILE: each start differs
//   --no-save       no save/restore in the hello
//   --no-teacher    no teacher in the hello
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "env/external_protocol.h"
#include "env/grid_nav.h"
#include "env/grid_teacher.h"

using rls::external::Kind;

namespace {

bool read_all(uint8_t* bytes, size_t size) {
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(0, bytes + done, size - done);
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

void write_all(const uint8_t* bytes, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(1, bytes, size);
    if (n <= 0) std::exit(1);
    bytes += n;
    size -= static_cast<size_t>(n);
  }
}

}  // namespace

int main(int argc, char** argv) {
  long exit_at = -1, hang_at = -1, short_at = -1, garbage_at = -1, nan_at = -1;
  uint32_t frame_side = rls::kFrameSide;
  bool text = false, save = true, teacher = true;
  uint32_t actions = 4;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : "0";
    if (flag == "--exit-at")
      exit_at = std::atol(value), ++i;
    else if (flag == "--hang-at")
      hang_at = std::atol(value), ++i;
    else if (flag == "--short-at")
      short_at = std::atol(value), ++i;
    else if (flag == "--garbage-at")
      garbage_at = std::atol(value), ++i;
    else if (flag == "--nan-at")
      nan_at = std::atol(value), ++i;
    else if (flag == "--frame")
      frame_side = static_cast<uint32_t>(std::atol(value)), ++i;
    else if (flag == "--text")
      text = true;
    else if (flag == "--no-save")
      save = false;
    else if (flag == "--no-teacher")
      teacher = false;
    else if (flag == "--grow") {
      long count = 0;
      if (std::FILE* in = std::fopen(value, "r")) {
        if (std::fscanf(in, "%ld", &count) != 1) count = 0;
        std::fclose(in);
      }
      actions = static_cast<uint32_t>(4 + count);
      if (std::FILE* out = std::fopen(value, "w")) {
        std::fprintf(out, "%ld\n", count + 1);
        std::fclose(out);
      }
      ++i;
    } else {
      std::fprintf(stderr, "fake_env: unknown flag %s\n", argv[i]);
      return 2;
    }
  }
  rls::GridNav grid;
  if (!rls::GridNav::create(rls::GridConfig::paper(5), &grid).ok()) return 1;
  rls::external::Hello hello;
  hello.actions = actions;
  hello.width = hello.height = frame_side;
  hello.flags =
      (teacher ? rls::external::kHasTeacher : 0u) | (save ? rls::external::kCanSaveState : 0u);
  hello.state_bytes = save ? 8 : 0;
  hello.states = 25;
  hello.teacher_steps = teacher ? 7 : 0;
  std::vector<uint8_t> reply(rls::external::kStepReplyBytes);
  std::vector<uint8_t> frame(rls::kFrameBytes);
  uint8_t request[16];
  long steps = 0;
  while (read_all(request, rls::external::kHeadBytes)) {
    const Kind kind = static_cast<Kind>(request[0]);
    const size_t size = rls::external::request_bytes(kind, hello);
    if (size > rls::external::kHeadBytes && !read_all(request + 4, size - 4)) return 1;
    size_t length = 0;
    switch (kind) {
      case Kind::kHello:
        if (text) {
          const char line[] = "hello, I am not an rlshape simulator\n";
          write_all(reinterpret_cast<const uint8_t*>(line), sizeof line - 1);
          ::pause();
        }
        length = rls::external::write_hello(hello, reply.data());
        break;
      case Kind::kReset:
        grid.reset();
        grid.observe(frame.data());
        length = rls::external::write_reset_reply(frame.data(), reply.data());
        break;
      case Kind::kStep: {
        ++steps;
        if (steps == exit_at) return 3;
        while (steps == hang_at)
          ::pause();
        const rls::StepResult result =
            grid.step(static_cast<int>(rls::external::read_u32(request + 4)));
        grid.observe(frame.data());
        length = rls::external::write_step_reply(steps == nan_at ? std::nanf("") : result.reward,
                                                 result.terminal, frame.data(), reply.data());
        if (steps == garbage_at) reply[0] = 9;
        if (steps == short_at) {
          write_all(reply.data(), length / 2);
          return 0;
        }
        break;
      }
      case Kind::kTeacher:
        length = rls::external::write_teacher_reply(rls::teacher_action(grid.x(), grid.y(), 3, 4),
                                                    reply.data());
        break;
      case Kind::kSave: {
        const uint64_t state = static_cast<uint64_t>(grid.save_state());
        length = rls::external::write_head(Kind::kSave, reply.data());
        for (int i = 0; i < 8; ++i)
          reply[length++] = static_cast<uint8_t>(state >> (8 * i));
        break;
      }
      case Kind::kRestore: {
        uint64_t state = 0;
        for (int i = 0; i < 8; ++i)
          state |= static_cast<uint64_t>(request[4 + i]) << (8 * i);
        if (!grid.restore_state(static_cast<int64_t>(state)).ok()) return 1;
        length = rls::external::write_head(Kind::kRestore, reply.data());
        break;
      }
      default:
        return 0;  // close, or anything else
    }
    write_all(reply.data(), length);
  }
  return 0;
}
