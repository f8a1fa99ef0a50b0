// The int16 activations' quantisation code (kernels/quantize.h), as the kernel table points at
// it: arguments validated by quantize.cc.
#pragma once

#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels::internal {

// kInvalidArgument naming the first non-finite value.
Status s16_quantize_dynamic_scalar(int count, const float* y, int q_max, int16_t* q, float* scale);
void s16_widen_u8_scalar(int count, const uint8_t* bytes, int16_t* q);

}  // namespace rls::kernels::internal
