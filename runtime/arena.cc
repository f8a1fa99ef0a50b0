#include "runtime/arena.h"

#include <cstring>

namespace rls {

Arena::Arena(void* base, size_t capacity_bytes)
    : base_(static_cast<uint8_t*>(base)), capacity_(base ? capacity_bytes : 0) {}

Status Arena::allocate(const char* name, size_t bytes, size_t alignment, void** out) {
  *out = nullptr;
  if (alignment == 0 || (alignment & (alignment - 1)) != 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "arena: alignment %zu for %s is not a power of two", alignment, name);
  }
  // Align the address, not the offset: the base need not be aligned itself.
  const uintptr_t address = reinterpret_cast<uintptr_t>(base_) + used_;
  const size_t padding = (alignment - address % alignment) % alignment;
  if (padding > remaining() || bytes > remaining() - padding) {
    if (padding == 0) {
      return Status::Error(StatusCode::kOutOfMemory, "arena: need %s B for %s, %s B left",
                           grouped(bytes).text, name, grouped(remaining()).text);
    }
    return Status::Error(StatusCode::kOutOfMemory,
                         "arena: need %s B (+%zu B alignment) for %s, %s B left",
                         grouped(bytes).text, padding, name, grouped(remaining()).text);
  }
  used_ += padding;
  *out = base_ + used_;
  if (record_ != nullptr) {
    if (record_->count < record_->capacity) {
      PlanBlock& block = record_->blocks[record_->count];
      std::strncpy(block.name, name, sizeof(block.name) - 1);
      block.name[sizeof(block.name) - 1] = '\0';
      block.bytes = bytes;
      block.alignment = alignment;
      block.offset = used_;
    }
    ++record_->count;
  }
  used_ += bytes;
  if (used_ > high_water_) high_water_ = used_;
  return Status::Ok();
}

void Arena::release(size_t mark) {
  if (mark < used_) used_ = mark;
}

}  // namespace rls
