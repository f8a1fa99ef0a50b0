#include "models/inference_network.h"

#include <cstdio>
#include <cstring>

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
static_assert(kWeightMaxHistory == layers::kMaxHistory, "the reader accepts every history");

// conv1's output rows per band of the int8 path at K > 1: as many as act_s16 (kConv1Out int16)
// holds the widened input rows of, 8 at K = 4, 3 at K = 8 (K = 1 widens its one frame whole, as
// before the history existed). Bands give the same bits as one call: every output's sum is exact.
int conv1_band_rows(int history) {
  const layers::ConvSpec c = layers::conv1_spec(history);
  const int input_rows = kConv1Out / (c.in_side * c.in_c);
  const int rows = (input_rows - c.kernel) / c.stride + 1;
  return rows < c.out_side() ? rows : c.out_side();
}
static_assert(layers::conv1_spec(layers::kMaxHistory).kernel * kFrameSide * layers::kMaxHistory <=
                  kConv1Out,
              "one output row's input rows fit act_s16 at every history");

// conv1 on output rows [first, first + rows) alone: the input rows under them, from row 0.
kernels::Conv2dShape conv1_band(int history, int rows) {
  kernels::Conv2dShape shape = conv_shape(0, 1, history);
  shape.in_h = (rows - 1) * shape.stride + shape.kernel_h;
  return shape;
}

// The int8 path's scratch: the most any of its layers asks for on any kernel path.
size_t s8_scratch_bytes(int history) {
  size_t most =
      kernels::s16_conv2d_direct_scratch_bytes(conv1_band(history, conv1_band_rows(history)));
  for (int i = 0; i < kConvCount; ++i) {
    const size_t b = kernels::s16_conv2d_direct_scratch_bytes(conv_shape(i, 1, history));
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
// act_f32, which is quantised into act_s16 for the next layer (the input, widened, starts there).
// The history's ring stores the K frames interleaved (pixel by pixel, oldest first), the layout
// conv1 reads: both paths then read it in place (f32 as uint8, int8 widening band by band) and
// no second K-frame block is needed to reorder a planar ring. The price is that a push moves
// K - 1 bytes per pixel, 21 KB at K = 4 against conv1's 3.3 M multiply-adds.
void InferenceNetwork::list_blocks(WeightDtype dtype, int history, BlockList& blocks) {
  if (history > 1) blocks.add("history", static_cast<size_t>(layers::input_count(history)), &ring_);
  if (dtype == WeightDtype::kF32) {
    blocks.add("act_a", kConv1Out, &act_a_);
    blocks.add("act_b", kConv2Out, &act_b_);
    return;
  }
  blocks.add("act_f32", kConv1Out, &act_f32_);
  blocks.add("act_s16", kConv1Out, &act_s16_);
  blocks.add_bytes("scratch", s8_scratch_bytes(history), &scratch_);
}

void InferenceNetwork::expected_tensors(int actions, int history, ExpectedTensor* out) {
  for (int i = 0; i < kTensorCount; ++i) {
    const ParameterTensor t = Network::tensor(actions, history, i);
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
  const uint32_t history = file.header().history;
  if (history < 1 || history > static_cast<uint32_t>(layers::kMaxHistory)) {
    return Status::Error(StatusCode::kInvalidArgument, "inference: history %u not in 1..%d",
                         history, layers::kMaxHistory);
  }
  // conv1.weight's shape is [32][8][8][history]: a file whose header and table disagree on the
  // history fails here, naming the tensor and both shapes.
  ExpectedTensor expected[kTensorCount];
  expected_tensors(static_cast<int>(actions), static_cast<int>(history), expected);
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
  sizing.list_blocks(file.header().dtype, static_cast<int>(file.header().history), blocks);
  blocks.plan(plan);
}

Status InferenceNetwork::bind(const WeightFile& file, const char* prefix, Arena& arena) {
  if (file_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "inference %s: bound twice", prefix);
  }
  RLS_RETURN_IF_ERROR(check(file));
  const WeightDtype dtype = file.header().dtype;
  const int actions = static_cast<int>(file.header().actions);
  const int history = static_cast<int>(file.header().history);
  BlockList blocks(prefix);
  list_blocks(dtype, history, blocks);
  // Until file_ is set the network counts as unbound, whatever a failed bind carved.
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  scratch_bytes_ = dtype == WeightDtype::kF32 ? 0 : s8_scratch_bytes(history);
  file_ = &file;
  dtype_ = dtype;
  actions_ = actions;
  history_ = history;
  history_filled_ = false;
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
  if (history_ > 1) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "inference: the file's network sees %d frames: forward(frame, "
                         "episode_start, q) keeps them, or forward_stack(frames, q)",
                         history_);
  }
  if (frame == nullptr || q_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "inference: null frame or q_out");
  }
  return dtype_ == WeightDtype::kF32 ? forward_f32(frame, q_out) : forward_w8a16(frame, q_out);
}

Status InferenceNetwork::forward(const uint8_t* frame, bool episode_start, float* q_out) {
  if (file_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "inference: forward before bind");
  }
  if (frame == nullptr || q_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "inference: null frame or q_out");
  }
  if (history_ == 1) return run(frame, q_out);
  if (!episode_start && !history_filled_) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "inference: no history yet: the first frame after bind starts an episode");
  }
  push_frame(frame, episode_start);
  return run(ring_, q_out);
}

Status InferenceNetwork::forward_stack(const uint8_t* const* frames, float* q_out) {
  if (file_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "inference: forward before bind");
  }
  if (frames == nullptr || q_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "inference: null frames or q_out");
  }
  for (int c = 0; c < history_; ++c) {
    if (frames[c] == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "inference: frame %d of %d is null", c,
                           history_);
    }
  }
  if (history_ == 1) return run(frames[0], q_out);
  const int k = history_;
  for (int p = 0; p < kFrameBytes; ++p)
    for (int c = 0; c < k; ++c)
      ring_[p * k + c] = frames[c][p];
  history_filled_ = true;
  return run(ring_, q_out);
}

void InferenceNetwork::push_frame(const uint8_t* frame, bool episode_start) {
  const int k = history_;
  uint8_t* at = ring_;
  if (episode_start && k == 4) {
    for (int p = 0; p < kFrameBytes; ++p, at += 4) {
      const uint32_t word = frame[p] * 0x01010101u;
      std::memcpy(at, &word, 4);
    }
  } else if (episode_start) {
    for (int p = 0; p < kFrameBytes; ++p, at += k)
      for (int c = 0; c < k; ++c)
        at[c] = frame[p];
  } else if (k == 4) {
    // The Nature DQN's history as one little-endian word a pixel: the oldest byte shifts out.
    for (int p = 0; p < kFrameBytes; ++p, at += 4) {
      uint32_t word;
      std::memcpy(&word, at, 4);
      word = (word >> 8) | static_cast<uint32_t>(frame[p]) << 24;
      std::memcpy(at, &word, 4);
    }
  } else {
    for (int p = 0; p < kFrameBytes; ++p, at += k) {
      for (int c = 0; c + 1 < k; ++c)
        at[c] = at[c + 1];
      at[k - 1] = frame[p];
    }
  }
  history_filled_ = true;
}

Status InferenceNetwork::run(const uint8_t* input, float* q_out) {
  return dtype_ == WeightDtype::kF32 ? forward_f32(input, q_out) : forward_w8a16(input, q_out);
}

Status InferenceNetwork::forward_f32(const uint8_t* input, float* q_out) {
  const WeightFile& f = *file_;
  // conv1 reads the input's bytes directly (scale 1/255): no float copy of the input.
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_direct_u8(conv_shape(0, 1, history_), input,
                                                    1.0f / 255.0f, f.tensor(0).f32(),
                                                    f.tensor(1).f32(), true, act_a_));
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_direct(
      conv_shape(1, 1, history_), act_a_, f.tensor(2).f32(), f.tensor(3).f32(), true, act_b_));
  RLS_RETURN_IF_ERROR(kernels::f32_conv2d_direct(
      conv_shape(2, 1, history_), act_b_, f.tensor(4).f32(), f.tensor(5).f32(), true, act_a_));
  // conv3's NHWC output is fc1's input flattened H,W,C, the order fc1.weight's columns use.
  RLS_RETURN_IF_ERROR(kernels::f32_dense_direct(1, kFc1In, kFc1Out, act_a_, f.tensor(6).f32(),
                                                f.tensor(7).f32(), true, act_b_));
  return kernels::f32_dense_direct(1, kFc1Out, actions_, act_b_, f.tensor(8).f32(),
                                   f.tensor(9).f32(), false, q_out);
}

// Not inlined: its shapes would otherwise sit in forward_w8a16's frame at K = 1 too, the deepest
// stack a controller's inference takes.
[[gnu::noinline]] Status InferenceNetwork::conv1_bands(const uint8_t* input) {
  const WeightFile& f = *file_;
  const kernels::Conv2dShape conv1 = conv_shape(0, 1, history_);
  const int band = conv1_band_rows(history_);
  const size_t input_row = static_cast<size_t>(conv1.in_w) * conv1.in_c;
  const size_t output_row = static_cast<size_t>(conv1.out_w()) * conv1.out_c;
  for (int oy = 0; oy < conv1.out_h(); oy += band) {
    const int rows = conv1.out_h() - oy < band ? conv1.out_h() - oy : band;
    const kernels::Conv2dShape shape = conv1_band(history_, rows);
    kernels::s16_widen_u8(static_cast<int>(input_row * shape.in_h),
                          input + static_cast<size_t>(oy) * conv1.stride * input_row, act_s16_);
    if (oy == 0) step_done(0);
    RLS_RETURN_IF_ERROR(kernels::s16_conv2d_direct(
        shape, act_s16_, 1.0f / 255.0f, f.tensor(0).s8(), f.tensor(0).scales, f.tensor(1).f32(),
        true, act_f32_ + static_cast<size_t>(oy) * output_row, scratch_, scratch_bytes_));
  }
  return Status::Ok();
}

Status InferenceNetwork::forward_w8a16(const uint8_t* input, float* q_out) {
  const WeightFile& f = *file_;
  // The input's bytes are its int16 activations already (scale 1/255): conv1's sums are exact.
  // One frame is widened whole; K frames a band of conv1's output rows at a time, the input rows
  // under them, each band's output rows a contiguous run of act_f32.
  if (history_ == 1) {
    kernels::s16_widen_u8(static_cast<int>(kFrameBytes), input, act_s16_);
    step_done(0);
    RLS_RETURN_IF_ERROR(kernels::s16_conv2d_direct(
        conv_shape(0, 1, 1), act_s16_, 1.0f / 255.0f, f.tensor(0).s8(), f.tensor(0).scales,
        f.tensor(1).f32(), true, act_f32_, scratch_, scratch_bytes_));
  } else {
    RLS_RETURN_IF_ERROR(conv1_bands(input));
  }
  step_done(1);
  float scale = 1.0f / 255.0f;
  for (int i = 0; i < kConvCount; ++i) {
    const kernels::Conv2dShape shape = conv_shape(i, 1, history_);
    if (i > 0) {
      RLS_RETURN_IF_ERROR(kernels::s16_conv2d_direct(
          shape, act_s16_, scale, f.tensor(2 * i).s8(), f.tensor(2 * i).scales,
          f.tensor(2 * i + 1).f32(), true, act_f32_, scratch_, scratch_bytes_));
      step_done(1 + 2 * i);
    }
    // The next layer's input: int16 with this frame's own scale, as fine as its int32 sums allow.
    const int next_k = i + 1 < kConvCount ? conv_shape(i + 1, 1, history_).patch() : kFc1In;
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
