#include "runtime/block_list.h"

#include <cstdint>
#include <cstdio>

namespace rls {

void BlockList::add_block(const char* name, size_t count, size_t element_bytes, size_t alignment,
                          void* target, Store writer) {
  if (count_ == kMaxBlocks) {
    overflowed_ = true;
    return;
  }
  blocks_[count_++] = Block{name, count, element_bytes, alignment, target, writer, phases_};
}

void BlockList::full_name(const char* name, char (&out)[sizeof(PlanBlock::name)]) const {
  if (prefix_ == nullptr) {
    std::snprintf(out, sizeof(out), "%s", name);
  } else {
    std::snprintf(out, sizeof(out), "%s.%s", prefix_, name);
  }
}

void BlockList::plan(Plan& plan) const {
  char name[sizeof(PlanBlock::name)];
  if (overflowed_) {
    // A size overflow under this list's name: the plan fails rather than undercount.
    full_name("too_many_blocks", name);
    plan.add_array(name, SIZE_MAX, 2);
    return;
  }
  for (int i = 0; i < count_; ++i) {
    const Block& block = blocks_[i];
    full_name(block.name, name);
    const uint32_t previous = block.phases != 0 ? plan.set_phases(block.phases) : plan.phases();
    plan.add_array(name, block.count, block.element_bytes, block.alignment);
    plan.set_phases(previous);
  }
}

Status BlockList::bind(Arena& arena) const {
  if (overflowed_) {
    return Status::Error(StatusCode::kOutOfMemory, "blocks of %s: more than %d in one list",
                         prefix_ != nullptr ? prefix_ : "an object", kMaxBlocks);
  }
  char name[sizeof(PlanBlock::name)];
  for (int i = 0; i < count_; ++i) {
    const Block& block = blocks_[i];
    full_name(block.name, name);
    void* address = nullptr;
    Status status;
    if (block.element_bytes != 0 && block.count > SIZE_MAX / block.element_bytes) {
      status = Status::Error(StatusCode::kOutOfMemory, "arena: %s asks for %zu x %zu B, overflow",
                             name, block.count, block.element_bytes);
    } else {
      status = arena.allocate(name, block.count * block.element_bytes, block.alignment, &address);
    }
    block.store(block.target, address);
    if (!status.ok()) return status;
  }
  return Status::Ok();
}

}  // namespace rls
