// Plan: every object states the memory it needs as named blocks before anything is allocated. The
// total is exact: carving the same blocks, in the same order, from a 64-byte-aligned region of
// total_bytes() leaves the arena's high-water mark equal to the total.
//
// Phases: a run may go through phases (P trained at startup, then the learning), and a block
// that lives in some of them only may share its bytes with blocks of the others, as a TFLM arena
// reuses its scratch. Each block carries the mask of the phases it lives in (kAllPhases, the
// default: the whole run). A block is placed at the lowest offset, at or past the end of the last
// block added before it with the same mask, where it overlaps no block whose mask meets its own;
// with one mask throughout that is plain bump order. The total is the highest end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "runtime/status.h"

namespace rls {

struct PlanBlock {
  char name[48];
  size_t bytes;
  size_t alignment;
  size_t offset;  // from a region aligned to Plan::kBaseAlignment
  uint32_t phases;
};

class Plan {
 public:
  static constexpr int kMaxBlocks = 160;
  static constexpr size_t kBaseAlignment = 64;
  static constexpr int kMaxPhases = 8;
  static constexpr uint32_t kAllPhases = 0xffffffffu;

  // Adds a block, living in the current phases (set_phases); alignment must be a power of two no
  // larger than kBaseAlignment. The first error (too many blocks, bad alignment, size overflow) is
  // kept and returned by status().
  void add(const char* name, size_t bytes, size_t alignment = kBaseAlignment);
  // Adds `count` elements of `element_bytes`, checking the multiplication.
  void add_array(const char* name, size_t count, size_t element_bytes,
                 size_t alignment = kBaseAlignment);

  // The bit of the phase called `name` (at most kMaxPhases names, each under 24 characters): the
  // same name gives the same bit. A failure fails the plan and gives 0.
  uint32_t phase(const char* name);
  // Blocks added from now on live in `phases` (phase bits or'ed, or kAllPhases); returns the mask
  // it replaces. 0 is refused (a block must live somewhere).
  uint32_t set_phases(uint32_t phases);
  uint32_t phases() const { return phases_; }
  int phase_count() const { return phase_count_; }
  const char* phase_name(int index) const { return phase_names_[index]; }

  // Appends the blocks of a plan laid out on its own, as one unit from the next base-aligned
  // offset: each keeps its offset within the unit and its phases (matched to this plan's by
  // name), and every block added later lies past the unit. An object whose blocks overlap by
  // phase plans them into a plan of its own, binds them with Arena::begin_layout, and adds that
  // plan here.
  void add_layout(const Plan& layout);

  const Status& status() const { return status_; }
  size_t total_bytes() const { return total_; }
  int block_count() const { return count_; }
  const PlanBlock& block(int index) const { return blocks_[index]; }
  // The bytes of the blocks living in every phase; of those living in the phase of bit
  // `phase_bit` (a lower bound on any layout's total); the highest end among the latter.
  size_t persistent_bytes() const;
  size_t phase_bytes(uint32_t phase_bit) const;
  size_t phase_high_water(uint32_t phase_bit) const;
  // What the blocks would take laid end to end, as a plan without phases lays them.
  size_t unphased_bytes() const;

  // Prints "block  bytes" rows and the total, numbers with thousands separators; with phases,
  // each row goes on with the block's phases and offset, and the bytes live in each phase and the
  // bytes the blocks would take without the overlay come before the total.
  void print(std::FILE* out) const;

 private:
  // The lowest offset >= floor, aligned, where `bytes` overlaps no block meeting `phases`.
  size_t place(size_t floor, size_t bytes, size_t alignment, uint32_t phases) const;
  void append(const char* name, size_t bytes, size_t alignment, size_t offset, uint32_t phases);
  void phase_text(uint32_t phases, char* out, size_t out_bytes) const;

  PlanBlock blocks_[kMaxBlocks];
  int count_ = 0;
  size_t total_ = 0;
  size_t floor_ = 0;  // past the last add_layout unit
  uint32_t phases_ = kAllPhases;
  char phase_names_[kMaxPhases][24] = {};
  int phase_count_ = 0;
  Status status_;
};

}  // namespace rls
