#include "runtime/plan.h"

#include <cstdint>
#include <cstring>

namespace rls {
namespace {

// `value` rounded up to `alignment` (a power of two); false on overflow.
bool align_up(size_t value, size_t alignment, size_t* out) {
  if (value > SIZE_MAX - (alignment - 1)) return false;
  *out = (value + alignment - 1) / alignment * alignment;
  return true;
}

}  // namespace

size_t Plan::place(size_t floor, size_t bytes, size_t alignment, uint32_t phases) const {
  size_t offset = 0;
  if (!align_up(floor, alignment, &offset)) return SIZE_MAX;
  // First fit: move past every block in the way until none is; each move goes up, so it ends.
  bool moved = true;
  while (moved) {
    moved = false;
    for (int i = 0; i < count_; ++i) {
      const PlanBlock& other = blocks_[i];
      if ((other.phases & phases) == 0 || other.bytes == 0 || bytes == 0) continue;
      const size_t other_end = other.offset + other.bytes;
      if (offset < other_end && other.offset < offset + bytes) {
        if (!align_up(other_end, alignment, &offset) || bytes > SIZE_MAX - offset) return SIZE_MAX;
        moved = true;
      }
    }
  }
  return offset;
}

void Plan::append(const char* name, size_t bytes, size_t alignment, size_t offset,
                  uint32_t phases) {
  PlanBlock& block = blocks_[count_++];
  std::strncpy(block.name, name, sizeof(block.name) - 1);
  block.name[sizeof(block.name) - 1] = '\0';
  block.bytes = bytes;
  block.alignment = alignment;
  block.offset = offset;
  block.phases = phases;
  if (offset + bytes > total_) total_ = offset + bytes;
}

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
  // Blocks of one mask follow each other in order (never into another's alignment padding).
  size_t floor = floor_;
  for (int i = count_ - 1; i >= 0; --i) {
    if (blocks_[i].phases == phases_) {
      const size_t end = blocks_[i].offset + blocks_[i].bytes;
      if (end > floor) floor = end;
      break;
    }
  }
  const size_t offset = place(floor, bytes, alignment, phases_);
  if (offset == SIZE_MAX || bytes > SIZE_MAX - offset) {
    status_ = Status::Error(StatusCode::kOutOfMemory, "plan: size overflow at %s", name);
    return;
  }
  append(name, bytes, alignment, offset, phases_);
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

uint32_t Plan::phase(const char* name) {
  for (int i = 0; i < phase_count_; ++i) {
    if (std::strcmp(phase_names_[i], name) == 0) return 1u << i;
  }
  if (status_.ok() &&
      (phase_count_ == kMaxPhases || std::strlen(name) >= sizeof(phase_names_[0]))) {
    status_ = Status::Error(StatusCode::kInvalidArgument,
                            "plan: phase %s: at most %d phases, names under %zu characters", name,
                            kMaxPhases, sizeof(phase_names_[0]));
  }
  if (!status_.ok()) return 0;
  std::snprintf(phase_names_[phase_count_], sizeof(phase_names_[0]), "%s", name);
  return 1u << phase_count_++;
}

uint32_t Plan::set_phases(uint32_t phases) {
  const uint32_t previous = phases_;
  if (phases == 0) {
    if (status_.ok()) {
      status_ = Status::Error(StatusCode::kInvalidArgument, "plan: blocks set to live in no phase");
    }
    return previous;
  }
  phases_ = phases;
  return previous;
}

void Plan::add_layout(const Plan& layout) {
  if (!status_.ok()) return;
  if (!layout.status().ok()) {
    status_ = layout.status();
    return;
  }
  if (count_ + layout.count_ > kMaxBlocks) {
    status_ = Status::Error(StatusCode::kOutOfMemory, "plan: more than %d blocks (at %s)",
                            kMaxBlocks, layout.count_ > 0 ? layout.blocks_[0].name : "a layout");
    return;
  }
  // The bits of the layout's phases in this plan.
  uint32_t bit_of[kMaxPhases] = {};
  for (int i = 0; i < layout.phase_count_; ++i)
    bit_of[i] = phase(layout.phase_names_[i]);
  if (!status_.ok()) return;
  size_t base = 0;
  if (!align_up(total_, kBaseAlignment, &base) || layout.total_ > SIZE_MAX - base) {
    status_ = Status::Error(StatusCode::kOutOfMemory, "plan: size overflow at %s",
                            layout.count_ > 0 ? layout.blocks_[0].name : "a layout");
    return;
  }
  for (int i = 0; i < layout.count_; ++i) {
    const PlanBlock& block = layout.blocks_[i];
    uint32_t phases = block.phases;
    if (phases != kAllPhases) {
      phases = 0;
      for (int b = 0; b < layout.phase_count_; ++b) {
        if ((block.phases & (1u << b)) != 0) phases |= bit_of[b];
      }
    }
    append(block.name, block.bytes, block.alignment, base + block.offset, phases);
  }
  if (base + layout.total_ > total_) total_ = base + layout.total_;
  floor_ = total_;
}

size_t Plan::persistent_bytes() const {
  size_t bytes = 0;
  for (int i = 0; i < count_; ++i) {
    if (blocks_[i].phases == kAllPhases) bytes += blocks_[i].bytes;
  }
  return bytes;
}

size_t Plan::phase_bytes(uint32_t phase_bit) const {
  size_t bytes = 0;
  for (int i = 0; i < count_; ++i) {
    if ((blocks_[i].phases & phase_bit) != 0) bytes += blocks_[i].bytes;
  }
  return bytes;
}

size_t Plan::phase_high_water(uint32_t phase_bit) const {
  size_t end = 0;
  for (int i = 0; i < count_; ++i) {
    const PlanBlock& block = blocks_[i];
    if ((block.phases & phase_bit) != 0 && block.offset + block.bytes > end) {
      end = block.offset + block.bytes;
    }
  }
  return end;
}

size_t Plan::unphased_bytes() const {
  size_t end = 0;
  for (int i = 0; i < count_; ++i) {
    size_t offset = 0;
    if (!align_up(end, blocks_[i].alignment, &offset) || blocks_[i].bytes > SIZE_MAX - offset) {
      return SIZE_MAX;
    }
    end = offset + blocks_[i].bytes;
  }
  return end;
}

void Plan::phase_text(uint32_t phases, char* out, size_t out_bytes) const {
  if (phases == kAllPhases) {
    std::snprintf(out, out_bytes, "all");
    return;
  }
  size_t used = 0;
  out[0] = '\0';
  for (int i = 0; i < phase_count_; ++i) {
    if ((phases & (1u << i)) == 0) continue;
    const int n =
        std::snprintf(out + used, out_bytes - used, "%s%s", used == 0 ? "" : "+", phase_names_[i]);
    if (n < 0 || static_cast<size_t>(n) >= out_bytes - used) break;
    used += static_cast<size_t>(n);
  }
}

void Plan::print(std::FILE* out) const {
  if (phase_count_ == 0) {
    std::fprintf(out, "%-40s %16s\n", "block", "bytes");
    for (int i = 0; i < count_; ++i) {
      std::fprintf(out, "%-40s %16s\n", blocks_[i].name, grouped(blocks_[i].bytes).text);
    }
    std::fprintf(out, "%-40s %16s\n", "total (with alignment)", grouped(total_).text);
    return;
  }
  std::fprintf(out, "%-40s %16s  %-24s %14s\n", "block", "bytes", "phases", "offset");
  char text[80];
  for (int i = 0; i < count_; ++i) {
    phase_text(blocks_[i].phases, text, sizeof(text));
    std::fprintf(out, "%-40s %16s  %-24s %14s\n", blocks_[i].name, grouped(blocks_[i].bytes).text,
                 text, grouped(blocks_[i].offset).text);
  }
  std::fprintf(out, "%-40s %16s\n", "blocks of every phase", grouped(persistent_bytes()).text);
  for (int p = 0; p < phase_count_; ++p) {
    char label[48];
    std::snprintf(label, sizeof(label), "live in %s", phase_names_[p]);
    std::fprintf(out, "%-40s %16s (up to %s)\n", label, grouped(phase_bytes(1u << p)).text,
                 grouped(phase_high_water(1u << p)).text);
  }
  std::fprintf(out, "%-40s %16s\n", "without the overlay", grouped(unphased_bytes()).text);
  std::fprintf(out, "%-40s %16s\n", "total (with alignment)", grouped(total_).text);
}

}  // namespace rls
