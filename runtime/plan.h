// Plan: every object states the memory it needs as named blocks before anything is allocated. The
// total is exact: carving the same blocks, in the same order, from a 64-byte-aligned region of
// total_bytes() leaves the arena's high-water mark equal to the total.
#pragma once

#include <cstddef>
#include <cstdio>

#include "runtime/status.h"

namespace rls {

struct PlanBlock {
  char name[48];
  size_t bytes;
  size_t alignment;
  size_t offset;  // from a region aligned to Plan::kBaseAlignment
};

class Plan {
 public:
  static constexpr int kMaxBlocks = 160;
  static constexpr size_t kBaseAlignment = 64;

  // Adds a block; alignment must be a power of two no larger than kBaseAlignment. The first error
  // (too many blocks, bad alignment, size overflow) is kept and returned by status().
  void add(const char* name, size_t bytes, size_t alignment = kBaseAlignment);
  // Adds `count` elements of `element_bytes`, checking the multiplication.
  void add_array(const char* name, size_t count, size_t element_bytes,
                 size_t alignment = kBaseAlignment);

  const Status& status() const { return status_; }
  size_t total_bytes() const { return total_; }
  int block_count() const { return count_; }
  const PlanBlock& block(int index) const { return blocks_[index]; }

  // Prints "block  bytes" rows and the total, numbers with thousands separators.
  void print(std::FILE* out) const;

 private:
  PlanBlock blocks_[kMaxBlocks];
  int count_ = 0;
  size_t total_ = 0;
  Status status_;
};

}  // namespace rls
