// Symmetric int8 weights and unsigned 8-bit activations, the quantisation of rlshape's int8 path.
//
// Weights: one scale per output channel (row of the [out][...] weight layout):
//   scale = max |w| / 127 over the row (1 for an all-zero row), q = clamp(round(w / scale), -127,
//   127)
// so the real weight is scale * q and -128 is never used (the range stays symmetric).
//
// Activations: every layer input of the DQN is non-negative (the frame, then ReLU outputs), so they
// are stored as uint8 with one scale per tensor and zero point 0: scale = max x / 255, computed at
// run time from the tensor itself (dynamic quantisation: no calibration data in the file, and
// twice the resolution of a symmetric int8 that would waste its negative half).
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels {

// q[r][c] and scales[r] for a [rows x cols] float matrix (row-major).
Status s8_quantize_rows(int rows, int cols, const float* w, int8_t* q, float* scales);

// q[i] = round(max(x[i], 0) / scale) with scale = max(x) / 255 written to *scale (1 when every
// x <= 0). Negative inputs (which a ReLU output never has) quantise to 0.
Status u8_quantize_activations(size_t count, const float* x, uint8_t* q, float* scale);

}  // namespace rls::kernels
