// The Nature-DQN's layer shapes (the paper's Table I) and the GEMM/convolution shapes each pass
// runs them as: shared by the network's bookkeeping (network.cc) and its passes
// (network_passes.cc). Internal to models/.
#pragma once

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "runtime/environment.h"

namespace rls::models::layers {

// Table I. The three convolutions, then two fully connected layers.
constexpr int kConvCount = 3;
struct ConvSpec {
  int in_side;
  int in_c;
  int out_c;
  int kernel;
  int stride;
  constexpr int out_side() const { return (in_side - kernel) / stride + 1; }
};
constexpr ConvSpec kConv[kConvCount] = {
    {kFrameSide, 1, 32, 8, 4},  // 84 -> 20
    {20, 32, 64, 4, 2},         // 20 -> 9
    {9, 64, 64, 3, 1},          // 9 -> 7
};
constexpr int kConv1Out = 20 * 20 * 32;  // per image, NHWC
constexpr int kConv2Out = 9 * 9 * 64;
constexpr int kConv3Out = 7 * 7 * 64;  // = fc1 fan-in
constexpr int kFc1In = kConv3Out;
constexpr int kFc1Out = 512;
constexpr int kInput = kFrameBytes;

static_assert(kConv[0].out_side() == 20 && kConv[1].out_side() == 9 && kConv[2].out_side() == 7,
              "Table I shapes");

inline kernels::Conv2dShape conv_shape(int layer, int batch) {
  const ConvSpec& spec = kConv[layer];
  kernels::Conv2dShape shape;
  shape.batch = batch;
  shape.in_h = spec.in_side;
  shape.in_w = spec.in_side;
  shape.in_c = spec.in_c;
  shape.out_c = spec.out_c;
  shape.kernel_h = spec.kernel;
  shape.kernel_w = spec.kernel;
  shape.stride = spec.stride;
  shape.pad = 0;
  return shape;
}

// Y[m x n] = X[m x k] W^T, W stored [n][k] (the fc layout), so the forward pass reads weights
// row by row as they are stored: no transposed copy.
inline kernels::GemmShape fc_forward_shape(int batch, int in, int out) {
  kernels::GemmShape shape;
  shape.m = batch;
  shape.n = out;
  shape.k = in;
  shape.trans_b = true;
  shape.lda = in;
  shape.ldb = in;
  shape.ldc = out;
  return shape;
}

// dW[out x in] = dY^T X: dY is stored [batch][out], hence trans_a.
inline kernels::GemmShape fc_weight_grad_shape(int batch, int in, int out) {
  kernels::GemmShape shape;
  shape.m = out;
  shape.n = in;
  shape.k = batch;
  shape.trans_a = true;
  shape.lda = out;
  shape.ldb = in;
  shape.ldc = in;
  return shape;
}

// dX[batch x in] = dY[batch x out] W[out x in].
inline kernels::GemmShape fc_input_grad_shape(int batch, int in, int out) {
  kernels::GemmShape shape;
  shape.m = batch;
  shape.n = in;
  shape.k = out;
  shape.lda = out;
  shape.ldb = in;
  shape.ldc = in;
  return shape;
}

}  // namespace rls::models::layers
