// The Nature-DQN network of the paper's Table I (the last K 84x84 frames in as conv1's K
// channels, K = 1 in the paper; `actions` values out):
// conv1 32x8x8/4, conv2 64x4x4/2, conv3 64x3x3/1, fc1 3136->512, out 512->actions; ReLU after all
// but the last. Q, the target Q' and the potential network P are all instances of it.
//
// Layout: activations NHWC; conv weights [out_c][kh][kw][in_c]; fc weights [out][in] with fc1's
// input flattened in H,W,C order (export permutes to PyTorch's C,H,W). All parameters live in one
// contiguous block (tensor by tensor, in table order) so optimisers, copies and checksums are one
// loop; gradients mirror it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "models/layer_table.h"
#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/status.h"

namespace rls::models {

using layers::kLayerCount;                     // conv1, conv2, conv3, fc1, out
constexpr int kTensorCount = 2 * kLayerCount;  // weight and bias per layer

struct NetworkConfig {
  int max_batch = 32;
  int actions = 4;
  // Training networks keep what backward needs and hold gradients; inference networks do not.
  bool trainable = true;
  int history = 1;  // frames per input (conv1's input channels), 1..layers::kMaxHistory
};

struct ParameterTensor {
  const char* name;  // "conv1.weight", "conv1.bias", ..., "out.bias"
  int rank;
  int64_t shape[4];  // in rlshape's layout (see above)
  size_t offset;     // in floats, into parameters()
  size_t count;
};

// The phases (Plan::set_phases masks) a network's blocks live in, for a plan whose blocks overlap
// by phase; 0: the phases the plan has set.
struct NetworkPhases {
  uint32_t parameters = 0;
  uint32_t gradients = 0;
  uint32_t activations = 0;  // frames, conv*_out, fc1_out (act_a, act_b of an inference network)
  uint32_t backward = 0;     // grad_a, grad_b: scratch of backward() only
};

class Network {
 public:
  // Parameter count for `actions` outputs and `history` input frames (1,680,036 for 4 and 1;
  // each further frame adds conv1's 2,048 weights of one channel).
  static size_t parameter_count(int actions, int history);
  static Status validate(const NetworkConfig& config);

  // Adds this network's blocks (parameters, gradients, activations) to a plan, names prefixed
  // with `prefix` ("q", "q_target", "p"), each group in its phases.
  static void plan(const NetworkConfig& config, const char* prefix, Plan& plan,
                   const NetworkPhases& phases = NetworkPhases());
  // Scratch that forward/backward need (im2col and GEMM packing), shared between networks.
  static size_t scratch_bytes(const NetworkConfig& config);
  // Carves the planned blocks from the arena, in plan order.
  Status bind(const NetworkConfig& config, const char* prefix, Arena& arena);

  // The reference initialisation: uniform +-gain*sqrt(3/fan_in); hidden gain 1, bias 0.1; output
  // gain 0.1, bias 0.01.
  void initialise(Rng& rng);
  // Copies every parameter of `source` (same actions) into this network.
  Status copy_parameters_from(const Network& source);

  // q_out[b][a] for b < batch. Input b is the history frames[b * K .. b * K + K - 1] (oldest
  // first), each a kFrameBytes u8 frame (pixel/255 is the input). conv1 reads the frames
  // themselves (kernels::f32_conv2d_forward_u8): no float copy of the batch is kept. A trainable
  // network keeps the frame pointers, and backward() reads the frames again for conv1's weight
  // gradient, so their bytes must not change until then (the pointer array itself may).
  Status forward(const uint8_t* const* frames, int batch, float* q_out, void* scratch,
                 size_t scratch_bytes);
  // One frame, for an action choice: the convolutions as forward() runs them, the fully
  // connected layers as matrix-vector products that read each weight once (kernels/gemv.h).
  // Those sum in another order than a batch's GEMM, so the values may differ from forward()'s in
  // the last bits: use forward() where a result must match a batched one (cached targets).
  // Leaves nothing for backward().
  // frames: the K frames of one input, oldest first.
  Status forward_one(const uint8_t* const* frames, float* q_out, void* scratch,
                     size_t scratch_bytes);
  // Told during backward() that parameters [offset, offset + count) have their final gradient and
  // will not be read again by this pass: a layer's weights and bias, output layer first. An
  // optimiser can update them there while their gradients are still in cache.
  struct GradientsReady {
    Status (*ready)(void* context, size_t offset, size_t count);
    void* context;
  };
  // Gradients (overwritten) of the loss whose d/dq is grad_q [batch x actions], for the batch of
  // the last forward() of this network. Trainable networks only. `ready` (optional) is called once
  // per layer; the ranges cover every parameter once.
  Status backward(const float* grad_q, void* scratch, size_t scratch_bytes,
                  const GradientsReady* ready = nullptr);

  // Mutable access counts as a change of the parameters (see generation()).
  float* parameters() {
    ++generation_;
    return parameters_;
  }
  const float* parameters() const { return parameters_; }
  // Changes whenever the parameters may have changed (bind, initialise, a copy, mutable access):
  // what a cache of this network's outputs is keyed by. Never 0.
  uint64_t generation() const { return generation_; }
  float* gradients() { return gradients_; }
  size_t parameter_count() const { return parameter_count(config_.actions, config_.history); }
  const NetworkConfig& config() const { return config_; }

  // The tensor table, in order, for export and checkpoints.
  static ParameterTensor tensor(int actions, int history, int index);

 private:
  NetworkConfig config_;
  float* parameters_ = nullptr;
  float* gradients_ = nullptr;
  // The last forward's frame pointers (trainable only: conv1's weight gradient reads them).
  const uint8_t** frames_ = nullptr;
  // Activations (NHWC) of the last forward: conv1..3, fc1 outputs.
  float* conv1_out_ = nullptr;
  float* conv2_out_ = nullptr;
  float* conv3_out_ = nullptr;
  float* fc1_out_ = nullptr;
  // Gradient buffers of the backward pass (trainable only).
  float* grad_a_ = nullptr;
  float* grad_b_ = nullptr;
  int last_batch_ = 0;
  uint64_t generation_ = 1;
};

}  // namespace rls::models
