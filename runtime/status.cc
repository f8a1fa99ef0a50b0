#include "runtime/status.h"

#include <cstdarg>
#include <cstdio>

namespace rls {

const char* status_code_name(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kOutOfMemory:
      return "out of memory";
    case StatusCode::kOutOfRange:
      return "out of range";
    case StatusCode::kDataLoss:
      return "data loss";
    case StatusCode::kIoError:
      return "i/o error";
    case StatusCode::kFailedPrecondition:
      return "failed precondition";
    case StatusCode::kUnimplemented:
      return "unimplemented";
  }
  return "unknown";
}

Status Status::Error(StatusCode code, const char* format, ...) {
  Status status;
  // An error must never read as success, even when a caller passes kOk by mistake.
  status.code_ = code == StatusCode::kOk ? StatusCode::kInvalidArgument : code;
  va_list args;
  va_start(args, format);
  std::vsnprintf(status.message_, kMessageCapacity, format, args);
  va_end(args);
  return status;
}

GroupedNumber grouped(uint64_t value) {
  char digits[24];
  int count = 0;
  do {
    digits[count++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  GroupedNumber out;
  int pos = 0;
  for (int i = count - 1; i >= 0; --i) {
    out.text[pos++] = digits[i];
    if (i > 0 && i % 3 == 0) out.text[pos++] = ',';
  }
  out.text[pos] = '\0';
  return out;
}

}  // namespace rls
