#include "runtime/plan.h"

#include <cstdint>
#include <cstring>

namespace rls {

void Plan::add(const char* name, size_t bytes, size_t alignment) {
  if (!status_.ok()) return;
  if (count_ == kMaxBlocks) {
    status_ = Status::Error(StatusCode::kOutOfMemory, "plan: more than %d blocks (at %s)",
                            kMaxBlocks, name);
    return;
  }
  if (alignment == 0 || (alignment & (alignment - 1)) != 0 || alignment > kBaseAlignment) {
    status_ = Status::Error(StatusCode::kInvalidArgument,
                            "plan: alignment %zu for %s must be a power of two <= %zu", alignment,
                            name, kBaseAlignment);
    return;
  }
  const size_t offset = (total_ + alignment - 1) / alignment * alignment;
  if (offset < total_ || bytes > SIZE_MAX - offset) {
    status_ = Status::Error(StatusCode::kOutOfMemory, "plan: size overflow at %s", name);
    return;
  }
  PlanBlock& block = blocks_[count_++];
  std::strncpy(block.name, name, sizeof(block.name) - 1);
  block.name[sizeof(block.name) - 1] = '\0';
  block.bytes = bytes;
  block.alignment = alignment;
  block.offset = offset;
  total_ = offset + bytes;
}

void Plan::add_array(const char* name, size_t count, size_t element_bytes, size_t alignment) {
  if (element_bytes != 0 && count > SIZE_MAX / element_bytes) {
    if (status_.ok()) {
      status_ = Status::Error(StatusCode::kOutOfMemory, "plan: %s: %zu x %zu B overflows", name,
                              count, element_bytes);
    }
    return;
  }
  add(name, count * element_bytes, alignment);
}

void Plan::print(std::FILE* out) const {
  std::fprintf(out, "%-40s %16s\n", "block", "bytes");
  for (int i = 0; i < count_; ++i) {
    std::fprintf(out, "%-40s %16s\n", blocks_[i].name, grouped(blocks_[i].bytes).text);
  }
  std::fprintf(out, "%-40s %16s\n", "total (with alignment)", grouped(total_).text);
}

}  // namespace rls
