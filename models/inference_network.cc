#include "models/inference_network.h"

#include <cstdio>

#include "kernels/conv2d.h"
#include "kernels/direct.h"
#include "kernels/direct_s16.h"
#include "kernels/quantize.h"
#include "models/layer_table.h"
#include "models/network.h"
#include "runtime/environment.h"

namespace rls::models {
namespace {

using layers::conv_shape;
using layers::kConv1Out;
using layers::kConv2Out;
using layers::kConv3Out;
using layers::kConvCount;
using layers::kFc1In;
using layers::kFc1Out;

constexpr int kMaxActions = 4096;
static_assert(kConv1Out >= kConv3Out && kConv2Out >= kFc1Out, "ping-pong buffer sizes");
static_assert(kConv1Out >= kFrameBytes, "the widened frame fits act_s16");

// The int8 path's scratch: the most any of its layers asks for on any kernel path.
size_t s8_scratch_bytes() {
  size_t most = 0;
  for (int i = 0; i < kConvCount; ++i) {
    const size_t b = kernels::s16_conv2d_direct_scratch_bytes(conv_shape(i, 1));
    most = b > most ? b : most;
  }
  const size_t fc1 = kernels::s16_dense_direct_scratch_bytes(kFc1In, kFc1Out);
  const size_t out = kernels::s16_dense_direct_scratch_bytes(kFc1Out, kMaxActions);
  most = fc1 > most ? fc1 : most;
  return out > most ? out : most;
}

void block_name(const char* prefix, const char* suffix, char (&name)[48]) {
  std::snprintf(name, sizeof(name), "%s.%s", prefix, suffix);
}

}  // namespace

// The last layer writes straight into the caller's q_out, so no block depends on the actions.
// f32 files: f32 activations in two ping-pong buffers. int8 files: every layer writes f32 into
// act_f32, which is quantised into act_s16 for the next layer (the frame, widened, starts there).
void InferenceNetwork::list_blocks(WeightDtype dtype, BlockList& blocks) {
  if (dtype == WeightDtype::kF32) {
    blocks.add("act_a", kConv1Out, &act_a_);
    blocks.add("act_b", kConv2Out, &act_b_);
    return;
  }
  blocks.add("act_f32", kConv1Out, &act_f32_);
  blocks.add("act_s16", kConv1Out, &act_s16_);
  blocks.add_bytes("scratch", s8_scratch_bytes(), &scratch_);
}

void InferenceNetwork::expected_tensors(int actions, ExpectedTensor* out) {
  for (int i = 0; i < kTensorCount; ++i) {
    const ParameterTensor t = Network::tensor(actions, i);
    ExpectedTensor& e = out[i];
    e.name = t.name;
    e.rank = t.rank;
    for (int d = 0; d < 4; ++d)
      e.shape[d] = d < t.rank ? static_cast<int32_t>(t.shape[d]) : 0;
    e.quantizable = i % 2 == 0;  // weights; biases (odd entries) stay f32
  }
}

Status InferenceNetwork::check(const WeightFile& file) {
  if (!file.valid()) {
    return Status::Error(StatusCode::kFailedPrecondition, "inference: weight file not opened");
  }
  const uint32_t actions = file.header().actions;
  if (actions < 1 || actions > static_cast<uint32_t>(kMaxActions)) {
    return Status::Error(StatusCode::kInvalidArgument, "inference: actions %u not in 1..%d",
                         actions, kMaxActions);
  }
  ExpectedTensor expected[kTensorCount];
  expected_tensors(static_cast<int>(actions), expected);
  return file.expect(WeightArch::kNatureDqn84, expected, kTensorCount);
}

void InferenceNetwork::plan(const WeightFile& file, const char* prefix, Plan& plan) {
  if (!check(file).ok()) {
    // A size overflow naming this network: the plan fails the way Network::plan's does.
    char name[48];
    block_name(prefix, "invalid_weights", name);
    plan.add_array(name, SIZE_MAX, 2);
    return;
  }
  // Only the sizes are read: the targets of a sizing object are never written.
  InferenceNetwork sizing;
  BlockList blocks(prefix);
  sizing.list_blocks(file.header().dtype, blocks);
  blocks.plan(plan);
}

Status InferenceNetwork::bind(const WeightFile& file, const char* prefix, Arena& arena) {
  if (file_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "inference %s: bound twice", prefix);
  }
  RLS_RETURN_IF_ERROR(check(file));
  const WeightDtype dtype = file.header().dtype;
  const int actions = static_cast<int>(file.header().actions);
  BlockList blocks(prefix);
  list_blocks(dtype, blocks);
  // Until file_ is set the network counts as unbound, whatever a failed bind carved.
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  scratch_bytes_ = dtype == WeightDtype::kF32 ? 0 : s8_scratch_bytes();
  file_ = &file;
  dtype_ = dtype;
  actions_ = actions;
  return Status::Ok();
}

int InferenceNetwork::greedy(const float* q, int actions) {
  int best = 0;
  for (int a = 1; a < actions; ++a)
    if (q[a] > q[best]) best = a;
  return best;
}

Status InferenceNetwork::forward(const uint8_t* frame, float* q_out) {
  if (file_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "inference: forward before bind");
  }
  if (frame == nullptr || q_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "inference: null frame or q_out");
  }
  return dtype_ == WeightDtype::kF32 ? forward_f32(frame, q_out) : forward_w8a16(frame, q_out);
}

Status InferenceNetwork::forward_f32(const uint8_t* frame, float* q_out) {
  const WeightFile& f = *file_;
  // conv1 reads the frame bytes directly (scale 1/255): no 28 KB float copy of the input.
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_direct_u8(
      conv_shape(0, 1), frame, 1.0f / 255.0f, f.tensor(0).f32(), f.tensor(1).f32(), true, act_a_));
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_direct(conv_shape(1, 1), act_a_, f.tensor(2).f32(),
                                                 f.tensor(3).f32(), true, act_b_));
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_direct(conv_shape(2, 1), act_b_, f.tensor(4).f32(),
                                                 f.tensor(5).f32(), true, act_a_));
  // conv3's NHWC output is fc1's input flattened H,W,C, the order fc1.weight's columns use.
  RLS_RETURN_IF_ERROR(kernels::f32_dense_direct(1, kFc1In, kFc1Out, act_a_, f.tensor(6).f32(),
                                                f.tensor(7).f32(), true, act_b_));
  return kernels::f32_dense_direct(1, kFc1Out, actions_, act_b_, f.tensor(8).f32(),
                                   f.tensor(9).f32(), false, q_out);
}

Status InferenceNetwork::forward_w8a16(const uint8_t* frame, float* q_out) {
  const WeightFile& f = *file_;
  // The frame's bytes are its int16 activations already (scale 1/255): conv1's sums are exact.
  kernels::s16_widen_u8(static_cast<int>(kFrameBytes), frame, act_s16_);
  step_done(0);
  float scale = 1.0f / 255.0f;
  for (int i = 0; i < kConvCount; ++i) {
    const kernels::Conv2dShape shape = conv_shape(i, 1);
    RLS_RETURN_IF_ERROR(kernels::s16_conv2d_direct(
        shape, act_s16_, scale, f.tensor(2 * i).s8(), f.tensor(2 * i).scales,
        f.tensor(2 * i + 1).f32(), true, act_f32_, scratch_, scratch_bytes_));
    step_done(1 + 2 * i);
    // The next layer's input: int16 with this frame's own scale, as fine as its int32 sums allow.
    const int next_k = i + 1 < kConvCount ? conv_shape(i + 1, 1).patch() : kFc1In;
    const int count = shape.out_h() * shape.out_w() * shape.out_c;
    RLS_RETURN_IF_ERROR(kernels::s16_quantize_dynamic(
        count, act_f32_, kernels::s16_activation_max(next_k), act_s16_, &scale));
    step_done(2 + 2 * i);
  }
  // conv3's NHWC output is fc1's input flattened H,W,C, the order fc1.weight's columns use.
  RLS_RETURN_IF_ERROR(kernels::s16_dense_direct(
      1, kFc1In, kFc1Out, act_s16_, scale, f.tensor(6).s8(), f.tensor(6).scales, f.tensor(7).f32(),
      true, act_f32_, scratch_, scratch_bytes_));
  step_done(7);
  RLS_RETURN_IF_ERROR(kernels::s16_quantize_dynamic(
      kFc1Out, act_f32_, kernels::s16_activation_max(kFc1Out), act_s16_, &scale));
  step_done(8);
  RLS_RETURN_IF_ERROR(kernels::s16_dense_direct(
      1, kFc1Out, actions_, act_s16_, scale, f.tensor(8).s8(), f.tensor(8).scales,
      f.tensor(9).f32(), false, q_out, scratch_, scratch_bytes_));
  step_done(9);
  return Status::Ok();
}

}  // namespace rls::models
