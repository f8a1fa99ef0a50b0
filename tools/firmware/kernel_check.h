// On-device check of the Cortex-M kernels (DSP: kernels/direct_cortexm_dsp_conv.cc,
// direct_cortexm_dsp_dense.cc; Helium: kernels/direct_s16_cortexm_mve.cc, quantize_cortexm_mve.cc):
// host tests cannot run them, so the firmware compares them bit for bit with the scalar references
// on ragged shapes the DQN does not have (odd channel and row counts, runs that are not a multiple
// of 8 or 4, unaligned inputs that the DSP code must see and fall back on; for MVE also the
// quantisation's edge values) and on the DQN's kernel rows of 128 and 192 values (the DSP code's
// unrolled rows), in memory the caller lends (the arena, once inference is done with it).
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/kernel_path.h"

namespace rls::firmware {

struct KernelCheck {
  int cases = 0;
  int mismatches = 0;
  int first_bad = -1;  // the first case that differed, or -1
};

// One path's kernels (kCortexMDsp or kCortexMMve), run with that path active. Needs about 48 KB
// of 8-byte-aligned memory.
KernelCheck check_cortexm_kernels(kernels::KernelPath path, uint8_t* memory, size_t bytes);

}  // namespace rls::firmware
