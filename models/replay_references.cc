#include "models/replay_references.h"

namespace rls::models {
namespace {

// Each state slot's count must be its references: one per transition end and one for the
// agent's current state. A count too low would free a state still in use once a transition is
// overwritten, one too high would hold its slot forever. Checked in place (no memory to spare):
// every reference taken off, every count then zero, every reference put back. At K = 1 the
// states are the frame slots; above, the stack slots (whose frames check_stack_references
// checks).
Status check_reference_counts(const Replay::View& view, size_t size, uint32_t current_slot) {
  const bool stacks = view.history > 1;
  uint32_t* ref_counts = stacks ? view.stack_ref_counts : view.ref_counts;
  const size_t frames = static_cast<size_t>(stacks ? view.stack_capacity : view.frame_capacity);
  bool underflow = false;
  size_t taken = 0;  // transitions whose references are off
  for (; taken < size && !underflow; ++taken) {
    uint32_t& a = ref_counts[view.frame_index[taken]];
    if (a == 0) {
      underflow = true;
      break;
    }
    --a;
    uint32_t& b = ref_counts[view.next_frame_index[taken]];
    if (b == 0) {
      ++a;
      underflow = true;
      break;
    }
    --b;
  }
  bool current_taken = false;
  if (!underflow && current_slot != Replay::kNoSlot) {
    if (ref_counts[current_slot] == 0) {
      underflow = true;
    } else {
      --ref_counts[current_slot];
      current_taken = true;
    }
  }
  size_t extra_slot = frames;
  for (size_t slot = 0; !underflow && slot < frames && extra_slot == frames; ++slot) {
    if (ref_counts[slot] != 0) extra_slot = slot;
  }
  const uint32_t extra = extra_slot < frames ? ref_counts[extra_slot] : 0;
  if (current_taken) ++ref_counts[current_slot];
  for (size_t i = 0; i < taken; ++i) {
    ++ref_counts[view.frame_index[i]];
    ++ref_counts[view.next_frame_index[i]];
  }
  if (underflow) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: %s slot counts fewer references than the transitions "
                         "make (transition %zu)",
                         stacks ? "stack" : "frame", taken);
  }
  if (extra_slot < frames) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: %s slot %zu counts %u references more than it has",
                         stacks ? "stack" : "frame", extra_slot, extra);
  }
  return Status::Ok();
}

// K > 1: each frame slot's count must be the number of live stacks' entries that name it.
Status check_stack_references(const Replay::View& view) {
  const size_t history = static_cast<size_t>(view.history);
  const size_t stacks = static_cast<size_t>(view.stack_capacity);
  const uint32_t frames = static_cast<uint32_t>(view.frame_capacity);
  bool underflow = false;
  size_t taken = 0;  // entries whose references are off, in stack order
  for (size_t s = 0; s < stacks && !underflow; ++s) {
    if (view.stack_ref_counts[s] == 0) continue;
    for (size_t c = 0; c < history; ++c) {
      const uint32_t f = view.stack_frames[s * history + c];
      if (f >= frames || view.ref_counts[f] == 0) {
        underflow = true;
        break;
      }
      --view.ref_counts[f];
      ++taken;
    }
  }
  size_t extra_slot = frames;
  for (size_t f = 0; !underflow && f < frames && extra_slot == frames; ++f) {
    if (view.ref_counts[f] != 0) extra_slot = f;
  }
  const uint32_t extra = extra_slot < frames ? view.ref_counts[extra_slot] : 0;
  for (size_t s = 0; s < stacks && taken > 0; ++s) {
    if (view.stack_ref_counts[s] == 0) continue;
    for (size_t c = 0; c < history && taken > 0; ++c, --taken)
      ++view.ref_counts[view.stack_frames[s * history + c]];
  }
  if (underflow) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: a frame slot counts fewer references than its stacks make");
  }
  if (extra_slot < frames) {
    return Status::Error(StatusCode::kDataLoss,
                         "checkpoint: frame slot %zu counts %u references more than its stacks "
                         "make",
                         extra_slot, extra);
  }
  return Status::Ok();
}

}  // namespace

Status check_replay_references(const Replay::View& view, size_t size, uint32_t current_slot) {
  RLS_RETURN_IF_ERROR(check_reference_counts(view, size, current_slot));
  if (view.history > 1) RLS_RETURN_IF_ERROR(check_stack_references(view));
  return Status::Ok();
}

}  // namespace rls::models
