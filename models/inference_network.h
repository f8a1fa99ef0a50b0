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
// History: a file's header says how many frames K the network sees (conv1's K input channels,
// the last K frames oldest first, models/layer_table.h). The network keeps them itself, in a ring
// in its arena: forward(frame, episode_start, q) pushes the new frame (at an episode's start it
// fills all K) and runs Q on the stack, so a controller hands over one camera frame per step as
// it does at K = 1. At K = 1 there is no ring and the frame is read in place.
//
// Arena (batch 1), named blocks of the plan:
//   f32:  act_a 51,200 B (conv1 out, conv3 out) + act_b 20,736 B (conv2 out, fc1 out) = 71,936 B
//         at K = 1; K > 1 adds history K x 7,056 B (100,160 B at K = 4, 128,384 B at K = 8).
//   int8: act_f32 51,200 B + act_s16 25,600 B + scratch 6,272 B (the DSP path's reordered fc1
//         input; the most any path's layer needs) = 83,072 B at K = 1; K > 1 adds history
//         K x 7,056 B (111,296 B at K = 4, 139,520 B at K = 8). conv1's int16 input is widened
//         into act_s16 a band of output rows at a time, so that block does not grow with K.
//   The frame (K = 1) or the ring (K > 1) is read as uint8 in place (int8: widened into act_s16).
//
// Use: WeightFile::open(flash, size, &file); InferenceNetwork::plan(file, "q", plan); carve an
// arena of plan.total_bytes(); net.bind(file, "q", arena); net.forward(frame, start, q) each step.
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
  static void expected_tensors(int actions, int history, ExpectedTensor* out);
  // Whether `file` holds this network: arch, tensor names/shapes/dtypes (conv1.weight's last
  // dimension the header's history), actions in 1..4096.
  static Status check(const WeightFile& file);

  // Adds the activation blocks for `file`'s dtype and history (and the history's ring for K > 1).
  // Nothing else: the weights stay in the file.
  static void plan(const WeightFile& file, const char* prefix, Plan& plan);
  // Checks the file and carves the planned blocks. The file (and the bytes it views) must outlive
  // the network.
  Status bind(const WeightFile& file, const char* prefix, Arena& arena);

  // One step of a controller: pushes `frame` (kFrameBytes of uint8, pixel/255 is the input) into
  // the history, filling all K with it when `episode_start`, and sets q_out[0..actions()-1] = Q of
  // the last K frames. The first call after bind must start an episode (kFailedPrecondition
  // otherwise: there is no history yet). At K = 1 this is forward(frame, q_out).
  Status forward(const uint8_t* frame, bool episode_start, float* q_out);
  // Q of one frame, for K = 1 files only (kFailedPrecondition at K > 1: one frame is not an input).
  Status forward(const uint8_t* frame, float* q_out);
  // Q of the stack frames[0..K-1], oldest first (for tests and tools that build stacks
  // themselves). The history becomes that stack: a later forward(frame, false, q) continues it.
  Status forward_stack(const uint8_t* const* frames, float* q_out);
  // Index of the first maximum of q[0..actions-1].
  static int greedy(const float* q, int actions);

  // The int8 forward's steps in order: the frame widened (at K > 1 the frame pushed into the
  // history and conv1's first band widened; the other bands count as conv1), then each layer and
  // the quantisation of its output for the next. A hook set here is called after each step with
  // its index (a profiler's lap, as the firmware's instruction counts by step); none is set by
  // default.
  static constexpr int kW8a16Steps = 10;
  static constexpr const char* kW8a16StepNames[kW8a16Steps] = {
      "frame", "conv1", "q1", "conv2", "q2", "conv3", "q3", "fc1", "q4", "out"};
  using StepHook = void (*)(void* context, int step);
  void set_step_hook(StepHook hook, void* context) {
    step_hook_ = hook;
    step_context_ = context;
  }

  int actions() const { return actions_; }
  int history() const { return history_; }
  WeightDtype dtype() const { return dtype_; }
  bool bound() const { return file_ != nullptr; }

 private:
  // The blocks of a file of `dtype` and `history`, walked by both plan() and bind(), each carved
  // into the member it names.
  void list_blocks(WeightDtype dtype, int history, BlockList& blocks);
  // The new frame into the ring (K > 1).
  void push_frame(const uint8_t* frame, bool episode_start);
  // Q of one input: K frames interleaved NHWC (the frame itself at K = 1, else the ring).
  Status run(const uint8_t* input, float* q_out);
  Status forward_f32(const uint8_t* input, float* q_out);
  // int8 weights on int16 activations ("W8A16", kernels/direct_s16.h).
  Status forward_w8a16(const uint8_t* input, float* q_out);
  // conv1 of the int8 path at K > 1, band by band (inference_network.cc).
  Status conv1_bands(const uint8_t* input);
  void step_done(int step) {
    if (step_hook_ != nullptr) step_hook_(step_context_, step);
  }

  const WeightFile* file_ = nullptr;
  WeightDtype dtype_ = WeightDtype::kF32;
  int actions_ = 0;
  int history_ = 1;
  bool history_filled_ = false;  // the ring holds K frames (K > 1)
  uint8_t* ring_ = nullptr;      // K > 1: the last K frames, interleaved as conv1 reads them
  float* act_a_ = nullptr;       // f32: conv1 and conv3 outputs
  float* act_b_ = nullptr;       // f32: conv2 and fc1 outputs
  float* act_f32_ = nullptr;     // int8: every layer's f32 output
  int16_t* act_s16_ = nullptr;   // int8: the frame, then every layer's quantised output
  void* scratch_ = nullptr;      // int8: the kernels' scratch
  size_t scratch_bytes_ = 0;
  StepHook step_hook_ = nullptr;
  void* step_context_ = nullptr;
};

}  // namespace rls::models
