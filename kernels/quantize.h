// Symmetric int8 weights, the quantisation of rlshape's int8 files: one scale per output channel
// (row of the [out][...] weight layout):
//   scale = max |w| / 127 over the row (1 for an all-zero row), q = clamp(round(w / scale), -127,
//   127)
// so the real weight is scale * q and -128 is never used (the range stays symmetric).
// Activations are not quantised: the int8 runtime keeps them f32 (models/inference_network.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels {

// q[r][c] and scales[r] for a [rows x cols] float matrix (row-major).
Status s8_quantize_rows(int rows, int cols, const float* w, int8_t* q, float* scales);

}  // namespace rls::kernels
