#include "runtime/arena.h"

#include <cstring>

namespace rls {

Arena::Arena(void* base, size_t capacity_bytes)
    : base_(static_cast<uint8_t*>(base)), capacity_(base ? capacity_bytes : 0) {}

void Arena::write_record(const char* name, size_t bytes, size_t alignment, size_t offset,
                         uint32_t phases) {
  if (record_ == nullptr) return;
  if (record_->count < record_->capacity) {
    PlanBlock& block = record_->blocks[record_->count];
    std::strncpy(block.name, name, sizeof(block.name) - 1);
    block.name[sizeof(block.name) - 1] = '\0';
    block.bytes = bytes;
    block.alignment = alignment;
    block.offset = offset;
    block.phases = phases;
  }
  ++record_->count;
}

Status Arena::begin_layout(const Plan& layout) {
  if (layout_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "arena: a layout inside a layout");
  }
  RLS_RETURN_IF_ERROR(layout.status());
  const uintptr_t address = reinterpret_cast<uintptr_t>(base_) + used_;
  const size_t padding =
      (Plan::kBaseAlignment - address % Plan::kBaseAlignment) % Plan::kBaseAlignment;
  const char* first = layout.block_count() > 0 ? layout.block(0).name : "an empty layout";
  const size_t bytes = overlay_ ? layout.total_bytes() : layout.unphased_bytes();
  if (padding > remaining() || bytes > remaining() - padding) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "arena: need %s B (+%zu B alignment) for the layout from %s, %s B left",
                         grouped(bytes).text, padding, first, grouped(remaining()).text);
  }
  layout_ = &layout;
  layout_base_ = used_ + padding;
  layout_next_ = 0;
  used_ = layout_base_;
  return Status::Ok();
}

Status Arena::end_layout() {
  if (layout_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "arena: end_layout without a layout");
  }
  const Plan& layout = *layout_;
  layout_ = nullptr;
  if (layout_next_ != layout.block_count()) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "arena: %d of the layout's %d blocks carved (next %s)", layout_next_,
                         layout.block_count(), layout.block(layout_next_).name);
  }
  used_ = layout_base_ + (overlay_ ? layout.total_bytes() : layout.unphased_bytes());
  if (used_ > high_water_) high_water_ = used_;
  return Status::Ok();
}

Status Arena::allocate(const char* name, size_t bytes, size_t alignment, void** out) {
  *out = nullptr;
  if (alignment == 0 || (alignment & (alignment - 1)) != 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "arena: alignment %zu for %s is not a power of two", alignment, name);
  }
  if (layout_ != nullptr) {
    if (layout_next_ == layout_->block_count()) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "arena: %s is past the layout's %d blocks", name,
                           layout_->block_count());
    }
    const PlanBlock& planned = layout_->block(layout_next_);
    if (std::strncmp(planned.name, name, sizeof(planned.name) - 1) != 0 || planned.bytes != bytes ||
        planned.alignment != alignment) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "arena: carving %s (%zu B, aligned %zu) where the layout has %s (%zu B, "
                           "aligned %zu)",
                           name, bytes, alignment, planned.name, planned.bytes, planned.alignment);
    }
    ++layout_next_;
    size_t offset = layout_base_ + planned.offset;
    if (!overlay_) offset = (used_ + alignment - 1) / alignment * alignment;  // end to end
    *out = base_ + offset;
    write_record(name, bytes, alignment, offset, planned.phases);
    if (offset + bytes > used_) used_ = offset + bytes;
    if (used_ > high_water_) high_water_ = used_;
    return Status::Ok();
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
  write_record(name, bytes, alignment, used_, Plan::kAllPhases);
  used_ += bytes;
  if (used_ > high_water_) high_water_ = used_;
  return Status::Ok();
}

void Arena::release(size_t mark) {
  if (layout_ != nullptr) return;  // a layout's blocks stay where it put them
  if (mark < used_) used_ = mark;
}

}  // namespace rls
