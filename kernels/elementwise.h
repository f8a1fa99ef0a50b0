// The small kernels around the GEMMs: frame conversion, bias/ReLU, the ReLU mask of the backward
// pass, bias gradients, max/argmax over actions and the TD Huber loss.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels {

// out[i] = in[i] * scale (u8 frames to floats; scale = 1/255).
Status f32_from_u8(size_t count, const uint8_t* in, float scale, float* out);
// The same for `frames` frames of `count` bytes each: frame f to out + f * count. Frames are
// split over the worker pool (a batch of 32 frames is 225,792 values).
Status f32_from_u8_frames(int frames, size_t count, const uint8_t* const* in, float scale,
                          float* out);
constexpr int kMaxStackChannels = 8;
// `stacks` stacks of `channels` frames of `pixels` bytes each, interleaved into NHWC floats with
// C = channels: stack s's frame c is in[s * channels + c], its pixel p goes to
// out[(s * pixels + p) * channels + c]. Each value is the same in[...] * scale as f32_from_u8's;
// one channel is f32_from_u8_frames. Stacks are split over the worker pool.
Status f32_from_u8_stacks(int stacks, int channels, size_t pixels, const uint8_t* const* in,
                          float scale, float* out);

// data[r][c] = relu?(data[r][c] + bias[c]) in place; bias may be null.
Status f32_bias_relu(int rows, int cols, const float* bias, bool relu, float* data);

// grad[i] = output[i] > 0 ? grad[i] : 0 (output is the ReLU's output).
Status f32_relu_backward(size_t count, const float* output, float* grad);

// grad_bias[c] = sum over rows of grad[r][c] (overwritten).
Status f32_column_sum(int rows, int cols, const float* grad, float* grad_bias);

// Per row: the maximum and the index of its first occurrence (argmax may be null).
Status f32_row_max_argmax(int rows, int cols, const float* data, float* max_out,
                          int32_t* argmax_out);

// TD Huber loss on the taken actions: d = q[b][action[b]] - target[b];
// loss_b = d^2/2 if |d| <= delta else delta*(|d| - delta/2). Returns the sum over the batch in
// *loss_sum; grad_q[b][a] = dloss/dq (zero except at the taken action). Also the sum of d^2/2 in
// *half_squared_sum (for the `mean` target-update rule); either output may be null.
Status f32_huber_td(int batch, int actions, const float* q, const int32_t* action,
                    const float* target, float delta, float* grad_q, float* loss_sum,
                    float* half_squared_sum);

// DeepMind's centred RMSProp, one step over `count` parameters (the optimiser's hot loop):
//   g = rho g + (1 - rho) d;  g2 = rho g2 + (1 - rho) d^2;  p -= lr d / sqrt(g2 - g^2 + epsilon).
// Split over parallel_runner() for large counts; bit-identical for any path and worker count.
Status f32_centred_rmsprop_step(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2);

}  // namespace rls::kernels
