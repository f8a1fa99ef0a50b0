// Symmetric int8 weights, the quantisation of rlshape's int8 files: one scale per output channel
// (row of the [out][...] weight layout):
//   scale = max |w| / 127 over the row (1 for an all-zero row), q = clamp(round(w / scale), -127,
//   127)
// so the real weight is scale * q and -128 is never used (the range stays symmetric).
// Activations of the int8 runtime (models/inference_network.h) are int16 with one scale per
// tensor, chosen per frame from the tensor itself (below).
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels {

// q[r][c] and scales[r] for a [rows x cols] float matrix (row-major).
Status s8_quantize_rows(int rows, int cols, const float* w, int8_t* q, float* scales);

// The largest activation integer a dot product of k int16 x int8 terms can take without its int32
// sum overflowing: min(32767, floor((2^31 - 1) / (127 k))). 32767 for k <= 516, 5,392 for 3,136.
int s16_activation_max(int k);

// Dynamic per-tensor int16 quantisation of count floats y (an activation tensor, every frame anew):
//   m = max |y|;  *scale = m / q_max;  q = sign(y) * trunc(|y| * (q_max / m) + 0.5), at most q_max
// (m = 0: scale 1, q = 0). So |y - scale * q| <= scale / 2 + rounding, and no value is clipped.
// The expression is the same on every target (no FMA contraction under -std=c++17), so all
// builds give the same integers. q must not overlap y. q_max in 1..32767; kInvalidArgument for a
// non-finite value.
Status s16_quantize_dynamic(int count, const float* y, int q_max, int16_t* q, float* scale);

// q[i] = bytes[i]: the uint8 frame as int16 activations (scale 1/255).
void s16_widen_u8(int count, const uint8_t* bytes, int16_t* q);

}  // namespace rls::kernels
