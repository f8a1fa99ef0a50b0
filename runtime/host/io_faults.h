// A test-only fault hook at the POSIX file layer (posix_file.cc and the run folder's lock): every
// open, read, write, fsync, close and rename of a file the programs write or read through that
// layer is numbered, and the Nth one can fail with EIO or ENOSPC, or kill the process (SIGKILL)
// just before it happens, so a test can try every failure of a run in turn, as SQLite's suite does.
//
// Driven by the environment for the programs, read once before main():
//   RLS_IO_FAULT=N:EIO|N:ENOSPC|N:KILL  fail (or die at) the Nth operation, N >= 1; a malformed
//                                       value stops the program with one line on stderr, exit 2
//   RLS_IO_LOG=FILE                     one line per operation as it happens, "N op path" (and
//                                       " <- EIO" etc. on the failed one): the run's count is the
//                                       last N, and a kill leaves the lines written before it
// and by arm()/count_only()/disarm() for C++ tests. Off (neither set nor armed), an operation
// costs one predictable branch; on, it allocates nothing (the log line is formatted on the stack).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls::io_faults {

enum class Op : uint8_t { kOpen, kRead, kWrite, kFsync, kClose, kRename };
enum class Fault : uint8_t { kNone, kEio, kEnospc, kKill };

const char* op_name(Op op);
const char* fault_name(Fault fault);

namespace detail {
extern bool g_active;
int intercept(Op op, const char* path);
}  // namespace detail

// Called by the file layer just before it does `op` on `path`: 0 to go ahead, or the errno to
// fail the operation with instead (for kKill the process never returns from here).
inline int before(Op op, const char* path) {
  if (__builtin_expect(!detail::g_active, 1)) return 0;
  return detail::intercept(op, path);
}

// Numbers operations from 1 again from now, and makes the `nth` one fail with `fault`.
void arm(uint64_t nth, Fault fault);
// Numbers operations from 1 again from now without failing any.
void count_only();
// Stops numbering and failing (the environment's log, if any, stays open but gets no lines).
void disarm();
// Operations numbered since the last arm() or count_only() (or since startup from the
// environment).
uint64_t count();

// Parses "N:EIO", "N:ENOSPC" or "N:KILL" (N a decimal >= 1, the name in any case); false with
// the reason in `error` (at most `error_size` bytes, NUL-terminated).
bool parse_fault(const char* text, uint64_t* nth, Fault* fault, char* error, size_t error_size);

}  // namespace rls::io_faults
