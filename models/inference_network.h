// Batch-1 inference of the Nature DQN straight from a flat weight file (runtime/weight_file.h):
// the weights are read where they lie (a mapped file, or flash on a Cortex-M), and only the
// activations live in the arena. Both file dtypes run:
//   f32: f32 activations, f32 direct convolutions (kernels/direct.h).
//   int8: int8 weights with per-output-channel scales on f32 activations ("W8A32"). conv1 reads
//         the uint8 frame and sums in exact int32; every later layer sums int8 weights times f32
//         activations and applies its row's scale, the f32 bias and ReLU. f32 activations cost
//         nothing in flash; with calibrated weights they kept the measured agents' Q within
//         0.0004 (5x5) to 0.0013 (15x15) of the f32 one, where 8-bit activations alone cost
//         0.004-0.009 and flipped greedy actions (docs/FORMAT.md).
//
// Arena (batch 1), named blocks of the plan, for both dtypes:
//   act_a 51,200 B (conv1 out, conv3 out) + act_b 20,736 B (conv2 out, fc1 out) = 71,936 B;
//   the frame is read as uint8 in place (no input buffer).
//
// Use: WeightFile::open(flash, size, &file); InferenceNetwork::plan(file, "q", plan); carve an
// arena of plan.total_bytes(); net.bind(file, "q", arena); net.forward(frame, q).
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/arena.h"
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

  int actions() const { return actions_; }
  WeightDtype dtype() const { return dtype_; }
  bool bound() const { return file_ != nullptr; }

 private:
  Status forward_f32(const uint8_t* frame, float* q_out);
  Status forward_s8(const uint8_t* frame, float* q_out);

  const WeightFile* file_ = nullptr;
  WeightDtype dtype_ = WeightDtype::kF32;
  int actions_ = 0;
  float* act_a_ = nullptr;  // conv1 and conv3 outputs
  float* act_b_ = nullptr;  // conv2 and fc1 outputs
};

}  // namespace rls::models
