// The Nature-DQN's layers, the paper's Table I, written down once: the trainable network, batch-1
// inference from weight files, the int8 export, the benchmarks and the tests all take their shapes
// from here. K 84x84 frames in (the history, K = 1 in the paper); conv1 32 filters 8x8 stride 4,
// conv2 64 4x4/2, conv3 64 3x3/1, each with ReLU; fc1 512 with ReLU; out one value per action,
// linear. Activations are NHWC, so a layer's output count is out_side^2 * out_c per image
// (models/network.h has the weight layout).
#pragma once

#include "kernels/conv2d.h"
#include "runtime/environment.h"

namespace rls::models::layers {

// One unpadded square convolution of Table I.
struct ConvSpec {
  int in_side;
  int in_c;
  int out_c;
  int kernel;
  int stride;
  constexpr int out_side() const { return (in_side - kernel) / stride + 1; }
  constexpr int patch() const { return kernel * kernel * in_c; }  // fan-in of one output
  constexpr int out_count() const { return out_side() * out_side() * out_c; }
};

constexpr int kConvCount = 3;
// The agent's input is its last K frames (--history K, 1 as in the paper, 4 as in the Nature
// DQN), stacked as conv1's K input channels, oldest first. K changes conv1's depth and nothing
// else of the table.
constexpr int kMaxHistory = 8;
constexpr ConvSpec conv1_spec(int history) {
  return ConvSpec{kFrameSide, history, 32, 8, 4};
}
// Each layer's input is the one before it's output: only the filters are Table I's own numbers.
constexpr ConvSpec kConv2Spec{conv1_spec(1).out_side(), conv1_spec(1).out_c, 64, 4, 2};
constexpr ConvSpec kConv3Spec{kConv2Spec.out_side(), kConv2Spec.out_c, 64, 3, 1};
constexpr ConvSpec conv_spec(int layer, int history) {
  return layer == 0 ? conv1_spec(history) : (layer == 1 ? kConv2Spec : kConv3Spec);
}

// Floats per input (K frames of pixels, NHWC with C = K) and per image of each layer's output.
constexpr int input_count(int history) {
  return kFrameBytes * history;
}
constexpr int kConv1Out = conv1_spec(1).out_count();
constexpr int kConv2Out = kConv2Spec.out_count();
constexpr int kConv3Out = kConv3Spec.out_count();
constexpr int kFc1In = kConv3Out;  // conv3's output flattened H,W,C
constexpr int kFc1Out = 512;
// The widest activation of one image (conv1's output), for buffers any layer's output must fit.
constexpr int kWidestActivation = kConv1Out;

static_assert(conv1_spec(1).out_side() == 20 && kConv2Spec.out_side() == 9 &&
                  kConv3Spec.out_side() == 7 && kFc1In == 3136,
              "Table I: 84 -> 20 -> 9 -> 7, fc1 3136 -> 512");
static_assert(kWidestActivation >= kConv2Out && kWidestActivation >= kConv3Out &&
                  kWidestActivation >= kFc1Out,
              "conv1's output is the widest");

// A convolution of Table I as the conv2d kernels take it, for `batch` images.
inline kernels::Conv2dShape conv_shape(const ConvSpec& spec, int batch) {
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

// Layer `layer` (0..2) for `batch` inputs of `history` frames each.
inline kernels::Conv2dShape conv_shape(int layer, int batch, int history) {
  return conv_shape(conv_spec(layer, history), batch);
}

// Any of Table I's weight layers (conv1, conv2, conv3, fc1, out) as one view, for code that walks
// them all alike (the int8 calibration): a convolution's filters or a dense layer's matrix, as
// rows (outputs) x cols (one output's fan-in).
constexpr int kLayerCount = kConvCount + 2;

struct LayerSpec {
  int layer;  // 0..kLayerCount-1
  bool conv;
  ConvSpec filters;  // conv only
  int in, out;       // dense only
  int rows() const { return conv ? filters.out_c : out; }
  int cols() const { return conv ? filters.patch() : in; }
  int out_side() const { return conv ? filters.out_side() : 1; }
  int out_count() const { return conv ? filters.out_count() : out; }
  kernels::Conv2dShape shape() const { return conv_shape(filters, 1); }  // conv only
};

inline LayerSpec layer_spec(int layer, int actions, int history) {
  if (layer < kConvCount) return {layer, true, conv_spec(layer, history), 0, 0};
  if (layer == kConvCount) return {layer, false, {}, kFc1In, kFc1Out};
  return {layer, false, {}, kFc1Out, actions};
}

}  // namespace rls::models::layers
