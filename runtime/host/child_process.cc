#include "runtime/host/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

extern char** environ;

namespace rls {
namespace {

void close_fd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

// A reply that comes within this many microseconds is read without sleeping in poll(). A sleeping
// reader is woken across cores, which on a VM costs about as much as the whole exchange; the
// built-in tasks served through the pipe reply in a few microseconds (BENCHMARKS.md, serve).
constexpr int64_t kSpinBeforePollUs = 50;

int64_t now_us() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return int64_t{t.tv_sec} * 1000000 + t.tv_nsec / 1000;
}

int64_t now_ms() {
  return now_us() / 1000;
}

// Milliseconds to the deadline as poll() takes them (never negative).
int remaining(int64_t deadline) {
  const int64_t left = deadline - now_ms();
  return left > 0 ? static_cast<int>(left) : 0;
}

}  // namespace

Status ChildProcess::start(char* const* argv) {
  if (pid_ > 0) return Status::Error(StatusCode::kFailedPrecondition, "already started");
  // A write to a program that has died must be an error to report, not a signal that kills us.
  ::signal(SIGPIPE, SIG_IGN);
  int in[2];   // its stdin: we write in[1]
  int out[2];  // its stdout: we read out[0]
  if (::pipe2(in, O_CLOEXEC) != 0) {
    return Status::Error(StatusCode::kIoError, "cannot make a pipe: %s", std::strerror(errno));
  }
  if (::pipe2(out, O_CLOEXEC) != 0) {
    const int error = errno;
    ::close(in[0]);
    ::close(in[1]);
    return Status::Error(StatusCode::kIoError, "cannot make a pipe: %s", std::strerror(error));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // dup2 clears close-on-exec on the copies, so the program keeps exactly these two.
  posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes,
                           POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);
  pid_t pid = -1;
  const int error = ::posix_spawnp(&pid, argv[0], &actions, &attributes, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  ::close(in[0]);
  ::close(out[1]);
  if (error != 0) {
    ::close(in[1]);
    ::close(out[0]);
    return Status::Error(StatusCode::kIoError, "cannot start it: %s", std::strerror(error));
  }
  pid_ = pid;
  to_child_ = in[1];
  from_child_ = out[0];
  ended_[0] = '\0';
  // Non-blocking, so that poll() and the deadline alone decide how long a call waits.
  ::fcntl(to_child_, F_SETFL, ::fcntl(to_child_, F_GETFL) | O_NONBLOCK);
  ::fcntl(from_child_, F_SETFL, ::fcntl(from_child_, F_GETFL) | O_NONBLOCK);
  return Status::Ok();
}

Status ChildProcess::write_all(const uint8_t* bytes, size_t size, int timeout_ms) {
  if (to_child_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "it is not running");
  const int64_t deadline = now_ms() + timeout_ms;
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(to_child_, bytes + done, size - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EPIPE) {
      reap(1000);
      return Status::Error(StatusCode::kIoError, "closed its stdin%s%s (%zu of %zu bytes sent)",
                           ended_[0] != '\0' ? " and " : "", ended_, done, size);
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      return Status::Error(StatusCode::kIoError, "cannot write to it: %s", std::strerror(errno));
    }
    pollfd p = {to_child_, POLLOUT, 0};
    const int ready = ::poll(&p, 1, remaining(deadline));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      return Status::Error(StatusCode::kIoError, "took no input for %d ms (%zu of %zu bytes sent)",
                           timeout_ms, done, size);
    }
  }
  return Status::Ok();
}

Status ChildProcess::read_exact(uint8_t* bytes, size_t size, int timeout_ms, size_t already) {
  size_t got = 0;
  return read_into(bytes, already, size, size, timeout_ms, false, &got);
}

Status ChildProcess::read_at_least(uint8_t* bytes, size_t least, size_t most, int timeout_ms,
                                   size_t* got) {
  return read_into(bytes, 0, least, most, timeout_ms, true, got);
}

Status ChildProcess::read_into(uint8_t* bytes, size_t done, size_t least, size_t most,
                               int timeout_ms, bool wait_first, size_t* got) {
  *got = done;
  if (from_child_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "it is not running");
  const int64_t deadline = now_ms() + timeout_ms;
  bool wait = wait_first;
  while (done < least) {
    if (wait) {
      const int64_t until = now_us() + kSpinBeforePollUs;
      ssize_t n = -1;
      while (now_us() < until) {
        n = ::read(from_child_, bytes + done, most - done);
        if (n >= 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) break;
      }
      if (n > 0) {
        done += static_cast<size_t>(n);
        *got = done;
        continue;
      }
    }
    if (wait) {
      pollfd p = {from_child_, POLLIN, 0};
      const int ready = ::poll(&p, 1, remaining(deadline));
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) {
        return Status::Error(
            StatusCode::kIoError,
            "sent no reply within %d.%03d s (%zu of %zu bytes came; --env-timeout)",
            timeout_ms / 1000, timeout_ms % 1000, done, least);
      }
      wait = false;
    }
    const ssize_t n = ::read(from_child_, bytes + done, most - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      *got = done;
      continue;
    }
    if (n == 0) {
      reap(1000);
      return Status::Error(StatusCode::kIoError, "%s after %zu of the %zu bytes of its reply",
                           ended_[0] != '\0' ? ended_ : "closed its stdout", done, least);
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      return Status::Error(StatusCode::kIoError, "cannot read from it: %s", std::strerror(errno));
    }
    wait = true;
  }
  return Status::Ok();
}

bool ChildProcess::reap(int wait_ms) {
  if (pid_ <= 0) return true;
  const int64_t deadline = now_ms() + wait_ms;
  for (;;) {
    int status = 0;
    const pid_t done = ::waitpid(pid_, &status, WNOHANG);
    if (done == pid_ || (done < 0 && errno != EINTR)) {
      if (done == pid_ && WIFEXITED(status)) {
        std::snprintf(ended_, sizeof ended_, "exited with status %d", WEXITSTATUS(status));
      } else if (done == pid_ && WIFSIGNALED(status)) {
        std::snprintf(ended_, sizeof ended_, "was killed by signal %d", WTERMSIG(status));
      } else {
        std::snprintf(ended_, sizeof ended_, "ended");
      }
      pid_ = -1;
      return true;
    }
    if (now_ms() >= deadline) return false;
    const timespec pause = {0, 5 * 1000 * 1000};
    ::nanosleep(&pause, nullptr);
  }
}

void ChildProcess::stop(int grace_ms) {
  close_fd(&to_child_);
  if (pid_ > 0 && !reap(grace_ms)) {
    ::kill(pid_, SIGKILL);
    reap(60 * 1000);
  }
  close_fd(&from_child_);
}

}  // namespace rls
