// On-device check of the Cortex-M DSP kernels (kernels/direct_cortexm_dsp.cc): host tests cannot
// run them, so the firmware compares them bit for bit with the scalar references on ragged shapes
// the DQN does not have (odd channel and row counts, runs that are not a multiple of 8 or 4,
// unaligned inputs that must fall back), in memory the caller lends (the arena, once inference is
// done with it).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls::firmware {

struct KernelCheck {
  int cases = 0;
  int mismatches = 0;
  int first_bad = -1;  // the first case that differed, or -1
};

// Needs about 48 KB of 8-byte-aligned memory.
KernelCheck check_dsp_kernels(uint8_t* memory, size_t bytes);

}  // namespace rls::firmware
