// ChildProcess: another program started without a shell (posix_spawnp), spoken to over its stdin
// and stdout, read with poll() and a time-out, and stopped at the end (its stdin closed, a grace
// period to exit, then SIGKILL). Host only. Nothing here allocates after start(): reads and writes
// go straight between the caller's buffers and the pipes.
//
// The program runs in a process group of its own, so Ctrl-C at a terminal reaches rlshape alone,
// which then finishes its step, checkpoints and stops the program itself; it gets SIGPIPE back
// at its default, and its stderr is rlshape's.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess() { stop(0); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // argv: null-terminated, argv[0] the program (searched in PATH when it has no '/'). The caller
  // keeps argv alive only for the call. Writes to a program that has exited fail with EPIPE
  // instead of killing this process: SIGPIPE is ignored from the first start on.
  Status start(char* const* argv);

  // All `size` bytes to its stdin, or, by `timeout_ms`, a Status saying how many went.
  Status write_all(const uint8_t* bytes, size_t size, int timeout_ms);
  // Exactly `size` bytes from its stdout, or a Status saying why not: no reply in time (with the
  // bytes that came), or its stdout closed (with how the program ended when it has). The first
  // `already` bytes are in `bytes` already (read_at_least brought them) and count as come.
  Status read_exact(uint8_t* bytes, size_t size, int timeout_ms, size_t already = 0);
  // At least `least` and at most `most` bytes from its stdout, *got how many: a reply whose size
  // its head tells comes in one read where it has come whole, not a read for the head and another
  // for the rest. It waits for the pipe before reading, as a reply asked for a moment ago is not
  // there yet. Fails as read_exact does, counting against `least`.
  Status read_at_least(uint8_t* bytes, size_t least, size_t most, int timeout_ms, size_t* got);

  // Closes its stdin, waits up to grace_ms for it to exit, then kills it; always reaps it.
  void stop(int grace_ms);

  bool running() const { return pid_ > 0; }
  // "exited with status 3", "was killed by signal 9", or "" while it runs.
  const char* how_it_ended() const { return ended_; }

 private:
  // Bytes from its stdout into bytes[done..most) until at least `least` have come; wait_first
  // polls before the first read.
  Status read_into(uint8_t* bytes, size_t done, size_t least, size_t most, int timeout_ms,
                   bool wait_first, size_t* got);
  // Reaps the program if it has ended within wait_ms, recording how.
  bool reap(int wait_ms);

  pid_t pid_ = -1;
  int to_child_ = -1;
  int from_child_ = -1;
  char ended_[64] = "";
};

}  // namespace rls
