// Status: an error code and a message with numbers in it, held inline so that reporting an error
// never touches the heap (the runtime runs in firmware with no allocator).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls {

enum class StatusCode : uint8_t {
  kOk = 0,
  kInvalidArgument,     // a caller passed a bad size, pointer or flag value
  kOutOfMemory,         // an arena or a caller-given buffer is too small
  kOutOfRange,          // an index or value outside its allowed range
  kDataLoss,            // a file or buffer is corrupt (CRC, magic, truncation)
  kIoError,             // the operating system refused a read or a write
  kFailedPrecondition,  // called in the wrong state (e.g. bound twice)
  kUnimplemented,       // the path exists but is not available on this build or CPU
};

const char* status_code_name(StatusCode code);

// [[nodiscard]]: every call that returns a Status must look at it. A call whose failure truly does
// not matter says so with static_cast<void>(...) and a comment giving the reason.
class [[nodiscard]] Status {
 public:
  static constexpr size_t kMessageCapacity = 200;

  Status() : code_(StatusCode::kOk) { message_[0] = '\0'; }
  static Status Ok() { return Status(); }
  // printf-style message; longer messages are truncated, never allocated.
  static Status Error(StatusCode code, const char* format, ...)
// Format strings are checked by every hosted build. Bare-metal ARM (newlib) is left out: its
// int32_t is `long`, so each "%d" given an int32_t would be flagged although both are the same
// 32-bit type on that ABI; the host builds check the same strings with int32_t = int.
#if defined(__GNUC__) && !(defined(__arm__) && !defined(__linux__))
      __attribute__((format(printf, 2, 3)))
#endif
      ;

  bool ok() const {
    return code_ == StatusCode::kOk;
  }
  StatusCode code() const {
    return code_;
  }
  const char* message() const {
    return message_;
  }

 private:
  StatusCode code_;
  char message_[kMessageCapacity];
};

// Formats a byte count or other integer with thousands separators ("1,234,567"), the way every
// memory error in rlshape prints its numbers.
struct GroupedNumber {
  char text[32];
};
GroupedNumber grouped(uint64_t value);

}  // namespace rls

#define RLS_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::rls::Status rls_status_ = (expr);        \
    if (!rls_status_.ok()) return rls_status_; \
  } while (0)
