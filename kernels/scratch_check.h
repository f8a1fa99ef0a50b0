// The one rule every kernel that takes caller-given scratch follows when the scratch will not do,
// whatever the entry point or the path (the scratch queries are the same on every path, so a
// caller's plan never depends on which one runs):
//   scratch null where the kernel needs some  -> kInvalidArgument, "<what>: scratch is null,
//                                                 need N B"
//   fewer bytes than the kernel needs          -> kOutOfMemory, "<what>: scratch has H B, need N B"
// A kernel whose query says 0 accepts a null scratch. A kernel that cannot align the scratch
// itself and is given a misaligned one answers kInvalidArgument. `detail`, when given, is
// appended to the message (the GEMM names its shape there). Internal to kernels/.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels::internal {

inline Status scratch_null_error(const char* what, size_t need, const char* detail = "") {
  return Status::Error(StatusCode::kInvalidArgument, "%s: scratch is null, need %s B%s", what,
                       grouped(need).text, detail);
}

inline Status scratch_short_error(const char* what, size_t have, size_t need,
                                  const char* detail = "") {
  return Status::Error(StatusCode::kOutOfMemory, "%s: scratch has %s B, need %s B%s", what,
                       grouped(have).text, grouped(need).text, detail);
}

// Both checks, for a kernel that uses the scratch where it lies.
inline Status check_scratch(const char* what, const void* scratch, size_t have, size_t need) {
  if (need > 0 && scratch == nullptr) return scratch_null_error(what, need);
  if (have < need) return scratch_short_error(what, have, need);
  return Status::Ok();
}

}  // namespace rls::kernels::internal
