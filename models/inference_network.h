// Batch-1 inference of the Nature DQN straight from a flat weight file (runtime/weight_file.h):
// the weights are read where they lie (a mapped file, or flash on a Cortex-M), and only the
// activations live in the arena. Both file dtypes run:
//   f32: f32 activations, f32 direct convolutions (kernels/direct.h).
//   int8: int8 weights with per-output-channel scales on int16 activations ("W8A16",
//         kernels/direct_s16.h): every layer sums q_x * q_w exactly in int32, then applies
//         (x_scale * w_scale[oc]), the f32 bias and ReLU in f32; its output is quantised to int16
//         for the next layer with one scale per tensor taken from that tensor on this frame
//         (kernels/quantize.h: max |y| maps to the largest integer the next layer's int32 sums
//         allow, 5,392 to 32,767), so nothing is ever clipped. conv1's input is the frame's bytes
//         (scale 1/255). Integer sums make every kernel path (scalar, AVX2, AVX-512 VNNI, NEON,
//         Cortex-M DSP) give the same bits. Against f32 activations (the previous int8 runtime)
//         this adds at most about 2^-13 of each tensor's range per layer (docs/FORMAT.md).
//
// Arena (batch 1), named blocks of the plan:
//   f32:  act_a 51,200 B (conv1 out, conv3 out) + act_b 20,736 B (conv2 out, fc1 out) = 71,936 B;
//   int8: act_f32 51,200 B + act_s16 25,600 B + scratch 6,272 B (the DSP path's reordered fc1
//         input; the most any path's layer needs) = 83,072 B.
//   The frame is read as uint8 in place (int8: widened into act_s16).
//
// Use: WeightFile::open(flash, size, &file); InferenceNetwork::plan(file, "q", plan); carve an
// arena of plan.total_bytes(); net.bind(file, "q", arena); net.forward(frame, q).
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/plan.h"
#include "runtime/status.h"
#include "runtime/weight_file.h"

namespace rls::models {

class InferenceNetwork {
 public:
  // The tensors a file for `actions` outputs must hold, in order (rlshape's layout, see
  // models/network.h), for WeightFile::expect. out must have room for kTensorCount entries.
  static void expected_tensors(int actions, ExpectedTensor* out);
  // Whether `file` holds this network: arch, tensor names/shapes/dtypes, actions in 1..4096.
  static Status check(const WeightFile& file);

  // Adds the activation blocks for `file`'s dtype. Nothing else: the weights stay in the file.
  static void plan(const WeightFile& file, const char* prefix, Plan& plan);
  // Checks the file and carves the planned blocks. The file (and the bytes it views) must outlive
  // the network.
  Status bind(const WeightFile& file, const char* prefix, Arena& arena);

  // q_out[0..actions()-1] = Q(frame), frame being kFrameBytes of uint8 (pixel/255 is the input).
  Status forward(const uint8_t* frame, float* q_out);
  // Index of the first maximum of q[0..actions-1].
  static int greedy(const float* q, int actions);

  // The int8 forward's steps in order: the frame widened, then each layer and the quantisation of
  // its output for the next. A hook set here is called after each step with its index (a
  // profiler's lap, as the firmware's instruction counts by step); none is set by default.
  static constexpr int kW8a16Steps = 10;
  static constexpr const char* kW8a16StepNames[kW8a16Steps] = {
      "frame", "conv1", "q1", "conv2", "q2", "conv3", "q3", "fc1", "q4", "out"};
  using StepHook = void (*)(void* context, int step);
  void set_step_hook(StepHook hook, void* context) {
    step_hook_ = hook;
    step_context_ = context;
  }

  int actions() const { return actions_; }
  WeightDtype dtype() const { return dtype_; }
  bool bound() const { return file_ != nullptr; }

 private:
  // The activation blocks of a file of `dtype`, walked by both plan() and bind(), each carved into
  // the member it names.
  void list_blocks(WeightDtype dtype, BlockList& blocks);
  Status forward_f32(const uint8_t* frame, float* q_out);
  // int8 weights on int16 activations ("W8A16", kernels/direct_s16.h).
  Status forward_w8a16(const uint8_t* frame, float* q_out);
  void step_done(int step) {
    if (step_hook_ != nullptr) step_hook_(step_context_, step);
  }

  const WeightFile* file_ = nullptr;
  WeightDtype dtype_ = WeightDtype::kF32;
  int actions_ = 0;
  float* act_a_ = nullptr;      // f32: conv1 and conv3 outputs
  float* act_b_ = nullptr;      // f32: conv2 and fc1 outputs
  float* act_f32_ = nullptr;    // int8: every layer's f32 output
  int16_t* act_s16_ = nullptr;  // int8: the frame, then every layer's quantised output
  void* scratch_ = nullptr;     // int8: the kernels' scratch
  size_t scratch_bytes_ = 0;
  StepHook step_hook_ = nullptr;
  void* step_context_ = nullptr;
};

}  // namespace rls::models
