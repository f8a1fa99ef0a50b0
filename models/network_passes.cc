// The network's passes: the batched forward pass (training and targets), the one-frame forward
// pass of a greedy action, and the backward pass with its per-layer "gradients ready" calls.
#include "kernels/conv2d.h"
#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "kernels/gemv.h"
#include "models/network.h"
#include "models/network_layers.h"

namespace rls::models {

using namespace layers;  // NOLINT(google-build-using-namespace): the layer table, internal

namespace {

// The network's input is pixel / 255, formed as conv1's im2col gathers each pixel.
constexpr float kPixelScale = 1.0f / 255.0f;

// conv1's input: the history frames of each input as its channels, oldest first (NHWC: channel
// c of pixel p is frame c's pixel p), which is the planes' order.
kernels::U8Planes frame_planes(const uint8_t* const* frames) {
  kernels::U8Planes planes;
  planes.planes = frames;
  planes.scale = kPixelScale;
  return planes;
}

}  // namespace

Status Network::forward(const uint8_t* const* frames, int batch, float* q_out, void* scratch,
                        size_t scratch_bytes) {
  if (parameters_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "network: forward before bind");
  }
  if (batch < 1 || batch > config_.max_batch) {
    return Status::Error(StatusCode::kInvalidArgument, "network: batch %d not in [1, %d]", batch,
                         config_.max_batch);
  }
  if (frames == nullptr || q_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "network: null frames or q_out");
  }
  last_batch_ = 0;  // a failed forward leaves nothing for backward to use
  const int actions = config_.actions;
  const int history = config_.history;
  for (int f = 0; f < batch * history; ++f) {
    if (frames[f] == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "network: frame %d is null", f);
    }
  }
  // backward() reads the frames again: keep their pointers, the caller's array may change.
  const int frame_count = batch * history;
  if (frames_ != nullptr) {
    for (int f = 0; f < frame_count; ++f)
      frames_[f] = frames[f];
  }
  const float* p = parameters_;
  ParameterTensor w[kTensorCount];
  for (int i = 0; i < kTensorCount; ++i)
    w[i] = tensor(actions, history, i);
  // Bias and ReLU are fused into every layer's kernel: no separate pass over the activations.
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_forward_u8(
      conv_shape(0, batch, history), frame_planes(frames), p + w[0].offset, p + w[1].offset, true,
      conv1_out_, scratch, scratch_bytes));
  float* conv_out[kConvCount] = {conv1_out_, conv2_out_, conv3_out_};
  // conv2 and conv3 read the output of the layer before.
  for (int layer = 1; layer < kConvCount; ++layer) {
    const kernels::Conv2dShape shape = conv_shape(layer, batch, history);
    const float* weights = p + w[2 * layer].offset;
    const float* bias = p + w[2 * layer + 1].offset;
    RLS_RETURN_IF_ERROR(kernels::f32_conv2d_forward(shape, conv_out[layer - 1], weights, bias, true,
                                                    conv_out[layer], scratch, scratch_bytes));
  }
  RLS_RETURN_IF_ERROR(kernels::f32_gemm(
      fc_forward_shape(batch, kFc1In, kFc1Out), conv3_out_, p + w[6].offset, fc1_out_,
      kernels::GemmEpilogue{p + w[7].offset, true}, scratch, scratch_bytes));
  RLS_RETURN_IF_ERROR(
      kernels::f32_gemm(fc_forward_shape(batch, kFc1Out, actions), fc1_out_, p + w[8].offset, q_out,
                        kernels::GemmEpilogue{p + w[9].offset, false}, scratch, scratch_bytes));
  last_batch_ = batch;
  return Status::Ok();
}

Status Network::forward_one(const uint8_t* const* frames, float* q_out, void* scratch,
                            size_t scratch_bytes) {
  if (parameters_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "network: forward before bind");
  }
  if (frames == nullptr || q_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "network: null frames or q_out");
  }
  last_batch_ = 0;
  const int actions = config_.actions;
  const int history = config_.history;
  for (int f = 0; f < history; ++f) {
    if (frames[f] == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "network: frame %d is null", f);
    }
  }
  const float* p = parameters_;
  ParameterTensor w[kTensorCount];
  for (int i = 0; i < kTensorCount; ++i)
    w[i] = tensor(actions, history, i);
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_forward_u8(
      conv_shape(0, 1, history), frame_planes(frames), p + w[0].offset, p + w[1].offset, true,
      conv1_out_, scratch, scratch_bytes));
  float* conv_out[kConvCount] = {conv1_out_, conv2_out_, conv3_out_};
  for (int layer = 1; layer < kConvCount; ++layer) {
    RLS_RETURN_IF_ERROR(kernels::f32_conv2d_forward(
        conv_shape(layer, 1, history), conv_out[layer - 1], p + w[2 * layer].offset,
        p + w[2 * layer + 1].offset, true, conv_out[layer], scratch, scratch_bytes));
  }
  RLS_RETURN_IF_ERROR(kernels::f32_gemv(kernels::GemvShape{kFc1Out, kFc1In, kFc1In},
                                        p + w[6].offset, conv3_out_, p + w[7].offset, true,
                                        fc1_out_));
  return kernels::f32_gemv(kernels::GemvShape{actions, kFc1Out, kFc1Out}, p + w[8].offset, fc1_out_,
                           p + w[9].offset, false, q_out);
}

Status Network::backward(const float* grad_q, void* scratch, size_t scratch_bytes,
                         const GradientsReady* ready) {
  if (!config_.trainable || gradients_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "network: backward on a network bound with trainable=false");
  }
  if (last_batch_ < 1) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "network: backward without a successful forward");
  }
  if (grad_q == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "network: null grad_q");
  }
  const int batch = last_batch_;
  const int actions = config_.actions;
  const int history = config_.history;
  ParameterTensor w[kTensorCount];
  for (int i = 0; i < kTensorCount; ++i)
    w[i] = tensor(actions, history, i);
  const float* p = parameters_;
  float* g = gradients_;
  const kernels::GemmEpilogue none{};
  // d weights and d bias of convolution `layer` from its input.
  auto conv_filter_gradient = [&](int layer, const float* input, const float* grad_output) {
    return kernels::f32_conv2d_backward_filter(conv_shape(layer, batch, history), input,
                                               grad_output, g + w[2 * layer].offset,
                                               g + w[2 * layer + 1].offset, scratch, scratch_bytes);
  };
  // Layer `layer`'s weight and bias (adjacent in the parameter block) are done.
  auto layer_done = [&](int layer) {
    if (ready == nullptr) return Status::Ok();
    const size_t offset = w[2 * layer].offset;
    return ready->ready(ready->context, offset,
                        w[2 * layer + 1].offset + w[2 * layer + 1].count - offset);
  };

  // The ReLU backward of a fully connected layer's input, fused into the GEMM that produces the
  // input gradient (the same test, output > 0, as f32_relu_backward: no extra pass).
  auto masked_by = [](const float* relu_output, int width) {
    kernels::GemmEpilogue e;
    e.relu_mask = relu_output;
    e.ldm = width;
    return e;
  };

  // out: dW = dQ^T fc1, db = column sums of dQ, d fc1 = dQ W masked by fc1's ReLU.
  RLS_RETURN_IF_ERROR(kernels::f32_gemm(fc_weight_grad_shape(batch, kFc1Out, actions), grad_q,
                                        fc1_out_, g + w[8].offset, none, scratch, scratch_bytes));
  RLS_RETURN_IF_ERROR(kernels::f32_column_sum(batch, actions, grad_q, g + w[9].offset));
  float* d_fc1 = grad_a_;
  RLS_RETURN_IF_ERROR(kernels::f32_gemm(fc_input_grad_shape(batch, kFc1Out, actions), grad_q,
                                        p + w[8].offset, d_fc1, masked_by(fc1_out_, kFc1Out),
                                        scratch, scratch_bytes));
  RLS_RETURN_IF_ERROR(layer_done(4));

  // fc1: the same three products; d conv3 is flattened H,W,C exactly as the forward read it.
  RLS_RETURN_IF_ERROR(kernels::f32_gemm(fc_weight_grad_shape(batch, kFc1In, kFc1Out), d_fc1,
                                        conv3_out_, g + w[6].offset, none, scratch, scratch_bytes));
  RLS_RETURN_IF_ERROR(kernels::f32_column_sum(batch, kFc1Out, d_fc1, g + w[7].offset));
  float* d_conv3 = grad_b_;
  RLS_RETURN_IF_ERROR(kernels::f32_gemm(fc_input_grad_shape(batch, kFc1In, kFc1Out), d_fc1,
                                        p + w[6].offset, d_conv3, masked_by(conv3_out_, kFc1In),
                                        scratch, scratch_bytes));
  RLS_RETURN_IF_ERROR(layer_done(3));

  // conv3 and conv2: filter gradient from the layer's input, then the input gradient, masked by
  // the ReLU that produced that input.
  float* d_conv2 = grad_a_;  // d fc1 is dead by now
  {
    const kernels::Conv2dShape shape = conv_shape(2, batch, history);
    RLS_RETURN_IF_ERROR(conv_filter_gradient(2, conv2_out_, d_conv3));
    RLS_RETURN_IF_ERROR(kernels::f32_conv2d_backward_data(shape, d_conv3, p + w[4].offset, d_conv2,
                                                          scratch, scratch_bytes));
    RLS_RETURN_IF_ERROR(layer_done(2));
    RLS_RETURN_IF_ERROR(
        kernels::f32_relu_backward(static_cast<size_t>(batch) * kConv2Out, conv2_out_, d_conv2));
  }
  float* d_conv1 = grad_b_;  // d conv3 is dead by now
  {
    const kernels::Conv2dShape shape = conv_shape(1, batch, history);
    RLS_RETURN_IF_ERROR(conv_filter_gradient(1, conv1_out_, d_conv2));
    RLS_RETURN_IF_ERROR(kernels::f32_conv2d_backward_data(shape, d_conv2, p + w[2].offset, d_conv1,
                                                          scratch, scratch_bytes));
    RLS_RETURN_IF_ERROR(layer_done(1));
    RLS_RETURN_IF_ERROR(
        kernels::f32_relu_backward(static_cast<size_t>(batch) * kConv1Out, conv1_out_, d_conv1));
  }
  // conv1: the input is the frames of the forward pass, read again as conv1's im2col gathers
  // them; they have no gradient to propagate.
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_backward_filter_u8(
      conv_shape(0, batch, history), frame_planes(frames_), d_conv1, g + w[0].offset,
      g + w[1].offset, scratch, scratch_bytes));
  return layer_done(0);
}

}  // namespace rls::models
