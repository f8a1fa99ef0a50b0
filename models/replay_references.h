// The check a loaded replay's reference counts must pass before the agent may use it: each
// state slot counts exactly the references its transitions and the agent's current state make,
// and at K > 1 each frame slot exactly those of the live stacks. A count too low would free a slot
// still in use once a transition is overwritten, one too high would hold its slot forever.
// Checked in place, with no memory to spare: the counts are taken down and put back.
#pragma once

#include <cstddef>
#include <cstdint>

#include "models/replay.h"
#include "runtime/status.h"

namespace rls::models {

// `size` transitions of `view`, the agent's current state slot (Replay::kNoSlot for none).
// kDataLoss naming the slot or transition where the counts disagree; the counts are unchanged.
Status check_replay_references(const Replay::View& view, size_t size, uint32_t current_slot);

}  // namespace rls::models
