// Arena: bump allocation over one caller-given region. Persistent blocks are carved once at
// startup; call-local scratch uses marks (take a mark, allocate, release back to it). Running out
// is a Status that names the block and gives the numbers, never a null pointer passed on.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

// Where an arena writes down what it carves (Arena::record): each allocation as a PlanBlock, its
// offset counted from the arena's base, so that a test can hold a bind against its plan.
struct AllocationRecord {
  PlanBlock* blocks = nullptr;
  int capacity = 0;
  int count = 0;  // every allocation since recording began, also those past capacity
};

class Arena {
 public:
  static constexpr size_t kDefaultAlignment = 64;  // one cache line; what the SIMD kernels want

  Arena() = default;
  Arena(void* base, size_t capacity_bytes);

  // Allocates `bytes` aligned to `alignment` (a power of two). On failure *out is set to nullptr
  // and the Status reads "arena: need N B for <name>, M B left".
  Status allocate(const char* name, size_t bytes, size_t alignment, void** out);

  template <typename T>
  Status allocate_array(const char* name, size_t count, T** out,
                        size_t alignment = kDefaultAlignment) {
    void* raw = nullptr;
    if (count != 0 && count > SIZE_MAX / sizeof(T)) {
      *out = nullptr;
      return Status::Error(StatusCode::kOutOfMemory, "arena: %s asks for %zu elements, overflow",
                           name, count);
    }
    Status status = allocate(name, count * sizeof(T), alignment, &raw);
    *out = static_cast<T*>(raw);
    return status;
  }

  size_t mark() const { return used_; }
  // Frees everything allocated after `mark` (scratch that lived for one call).
  void release(size_t mark);

  size_t capacity() const { return capacity_; }
  size_t used() const { return used_; }
  size_t remaining() const { return capacity_ - used_; }
  size_t high_water() const { return high_water_; }
  uint8_t* base() const { return base_; }

  // From now on, writes every successful allocation into `record` (null: stop). The record must
  // outlive the recording.
  void record(AllocationRecord* record) { record_ = record; }

  // Carves a plan's blocks where it placed them (blocks of different phases share bytes): from the
  // next Plan::kBaseAlignment-aligned address, the allocations that follow must be `layout`'s
  // blocks in its order, the same names, sizes and alignments, each put at its offset; then
  // end_layout() checks every block was carved and moves past the layout's total. The layout must
  // outlive the carving; the region must be aligned as a plan's.
  Status begin_layout(const Plan& layout);
  Status end_layout();
  // false: a layout's blocks are carved end to end instead, in its order and each at the next
  // address of its alignment, as a plan without phases lays them (the layout's unphased_bytes()):
  // the same objects with no byte shared, to check that the overlay changes no result.
  void set_overlay(bool overlay) { overlay_ = overlay; }

 private:
  void write_record(const char* name, size_t bytes, size_t alignment, size_t offset,
                    uint32_t phases);

  uint8_t* base_ = nullptr;
  size_t capacity_ = 0;
  size_t used_ = 0;
  size_t high_water_ = 0;
  AllocationRecord* record_ = nullptr;
  const Plan* layout_ = nullptr;
  size_t layout_base_ = 0;
  int layout_next_ = 0;
  bool overlay_ = true;
};

// Releases an arena back to a mark when the scope ends.
class ArenaScope {
 public:
  explicit ArenaScope(Arena& arena) : arena_(arena), mark_(arena.mark()) {}
  ~ArenaScope() { arena_.release(mark_); }
  ArenaScope(const ArenaScope&) = delete;
  ArenaScope& operator=(const ArenaScope&) = delete;

 private:
  Arena& arena_;
  size_t mark_;
};

}  // namespace rls
