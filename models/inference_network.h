// Batch-1 inference of the Nature DQN straight from a flat weight file (runtime/weight_file.h):
// the weights are read where they lie (a mapped file, or flash on a Cortex-M), and only the
// activations live in the arena. Both file dtypes run:
//   f32: f32 activations, f32 direct convolutions (kernels/direct.h).
//   int8: int8 weights with per-output-channel scales; every layer input quantised to uint8 with
//         a per-tensor scale computed at run time (kernels/quantize.h); int32 accumulation; the
//         layer output dequantised to f32 with the f32 bias added, ReLU, then quantised again for
//         the next layer. The last layer's output (Q) stays f32.
//
// Arena (batch 1), named blocks of the plan:
//   f32:  act_a 51,200 B (conv1 out, conv3 out) + act_b 20,736 B (conv2 out, fc1 out)  = 71,936 B
//   int8: act_f32 51,200 B (each layer's f32 output) + act_u8_a 12,800 B + act_u8_b 5,184 B
//         + the frame is read as uint8 in place (no input buffer)                      = 69,184 B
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
  float* act_a_ = nullptr;       // f32: conv1/conv3 outputs; int8: every layer's f32 output
  float* act_b_ = nullptr;       // f32 only: conv2/fc1 outputs
  uint8_t* act_u8_a_ = nullptr;  // int8 only: conv1 out, conv3 out quantised
  uint8_t* act_u8_b_ = nullptr;  // int8 only: conv2 out, fc1 out quantised
};

}  // namespace rls::models
