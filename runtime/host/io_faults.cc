#include "runtime/host/io_faults.h"

#include <fcntl.h>
#include <signal.h>
#include <strings.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace rls::io_faults {
namespace detail {
bool g_active = false;
}  // namespace detail

namespace {

// Atomic: the file layer may be used from several threads (a test's, a tool's pool never is).
std::atomic<uint64_t> g_count{0};
uint64_t g_nth = 0;
Fault g_fault = Fault::kNone;
int g_log_fd = -1;

void log_line(uint64_t n, Op op, const char* path, const char* outcome) {
  if (g_log_fd < 0) return;
  // Paths past the buffer are cut: the line is for a person or a test matching a file name.
  char line[1200];
  int length =
      std::snprintf(line, sizeof(line), "%llu %s %s%s%s\n", static_cast<unsigned long long>(n),
                    op_name(op), path, outcome[0] != '\0' ? " <- " : "", outcome);
  if (length < 0) return;
  if (static_cast<size_t>(length) >= sizeof(line)) {
    length = static_cast<int>(sizeof(line) - 1);
    line[length - 1] = '\n';
  }
  // O_APPEND: each line lands whole even if two threads log at once.
  for (ssize_t done = 0; done < length;) {
    const ssize_t got = ::write(g_log_fd, line + done, static_cast<size_t>(length - done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return;
    done += got;
  }
}

const char* program_name() {
#ifdef __GLIBC__
  return program_invocation_short_name;
#else
  return "rlshape";
#endif
}

// Read once before main(): a program never sees the variables change under it, and the one-line
// refusal of a bad value comes before the program has touched a file.
struct FromEnvironment {
  FromEnvironment() {
    const char* fault = std::getenv("RLS_IO_FAULT");
    const char* log = std::getenv("RLS_IO_LOG");
    if (fault != nullptr && fault[0] != '\0') {
      char error[256];
      uint64_t nth = 0;
      Fault kind = Fault::kNone;
      if (!parse_fault(fault, &nth, &kind, error, sizeof(error))) {
        std::fprintf(stderr, "%s: RLS_IO_FAULT: %s\n", program_name(), error);
        std::exit(2);
      }
      g_nth = nth;
      g_fault = kind;
      detail::g_active = true;
    }
    if (log != nullptr && log[0] != '\0') {
      g_log_fd = ::open(log, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
      if (g_log_fd < 0) {
        std::fprintf(stderr, "%s: RLS_IO_LOG: cannot create %s: %s\n", program_name(), log,
                     std::strerror(errno));
        std::exit(2);
      }
      detail::g_active = true;
    }
  }
};
const FromEnvironment g_from_environment;

}  // namespace

const char* op_name(Op op) {
  switch (op) {
    case Op::kOpen:
      return "open";
    case Op::kRead:
      return "read";
    case Op::kWrite:
      return "write";
    case Op::kFsync:
      return "fsync";
    case Op::kClose:
      return "close";
    case Op::kRename:
      return "rename";
  }
  return "?";
}

const char* fault_name(Fault fault) {
  switch (fault) {
    case Fault::kNone:
      return "none";
    case Fault::kEio:
      return "EIO";
    case Fault::kEnospc:
      return "ENOSPC";
    case Fault::kKill:
      return "KILL";
  }
  return "?";
}

namespace detail {

int intercept(Op op, const char* path) {
  const uint64_t n = g_count.fetch_add(1, std::memory_order_relaxed) + 1;
  if (n != g_nth || g_fault == Fault::kNone) {
    log_line(n, op, path, "");
    return 0;
  }
  log_line(n, op, path, fault_name(g_fault));
  switch (g_fault) {
    case Fault::kKill:
      // As a crash or the OOM killer would: no destructor, no atexit, no flush.
      ::kill(::getpid(), SIGKILL);
      ::_exit(137);  // not reached
    case Fault::kEnospc:
      return ENOSPC;
    default:
      return EIO;
  }
}

}  // namespace detail

void arm(uint64_t nth, Fault fault) {
  g_count.store(0, std::memory_order_relaxed);
  g_nth = nth;
  g_fault = fault;
  detail::g_active = true;
}

void count_only() {
  arm(0, Fault::kNone);
}

void disarm() {
  g_nth = 0;
  g_fault = Fault::kNone;
  detail::g_active = false;
}

uint64_t count() {
  return g_count.load(std::memory_order_relaxed);
}

bool parse_fault(const char* text, uint64_t* nth, Fault* fault, char* error, size_t error_size) {
  const char* colon = std::strchr(text, ':');
  uint64_t n = 0;
  bool digits = colon != nullptr && colon != text;
  for (const char* p = text; digits && p < colon; ++p) {
    if (*p < '0' || *p > '9' || n > (UINT64_MAX - 9) / 10) {
      digits = false;
      break;
    }
    n = n * 10 + static_cast<uint64_t>(*p - '0');
  }
  Fault kind = Fault::kNone;
  if (digits) {
    const char* name = colon + 1;
    if (strcasecmp(name, "EIO") == 0) kind = Fault::kEio;
    if (strcasecmp(name, "ENOSPC") == 0) kind = Fault::kEnospc;
    if (strcasecmp(name, "KILL") == 0) kind = Fault::kKill;
  }
  if (!digits || n == 0 || kind == Fault::kNone) {
    std::snprintf(error, error_size,
                  "'%s' is not N:EIO, N:ENOSPC or N:KILL (N an operation, 1 or more)", text);
    return false;
  }
  *nth = n;
  *fault = kind;
  return true;
}

}  // namespace rls::io_faults
