// The network's bookkeeping: the parameter table, the memory plan and binding, initialisation
// and copies. The passes are in network_passes.cc.
#include "models/network.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "models/network_layers.h"
#include "runtime/environment.h"

namespace rls::models {
namespace {

using namespace layers;  // NOLINT(google-build-using-namespace): the layer table, internal

// Large enough for 4,096 actions x 65,536 images without any size_t product overflowing.
constexpr int kMaxActions = 4096;
constexpr int kMaxBatch = 65536;

const char* const kTensorNames[kTensorCount] = {
    "conv1.weight", "conv1.bias", "conv2.weight", "conv2.bias", "conv3.weight",
    "conv3.bias",   "fc1.weight", "fc1.bias",     "out.weight", "out.bias",
};

size_t max_size(size_t a, size_t b) {
  return a > b ? a : b;
}

// Per-image float counts of the two ping-pong buffers of an inference network: A holds conv2's
// and fc1's outputs, B conv1's and conv3's (each layer reads one and writes the other; conv1
// reads the frames themselves).
constexpr size_t kPingFloats = kConv2Out > kFc1Out ? kConv2Out : kFc1Out;
constexpr size_t kPongFloats = kConv1Out > kConv3Out ? kConv1Out : kConv3Out;
// Backward buffers of a training network: A holds d fc1 and d conv2, B d conv3 and d conv1.
constexpr size_t kGradAFloats = kFc1Out > kConv2Out ? kFc1Out : kConv2Out;
constexpr size_t kGradBFloats = kConv3Out > kConv1Out ? kConv3Out : kConv1Out;

// Where bind() carves the blocks first, so that a failed bind leaves the network unbound.
struct BlockTargets {
  float* parameters = nullptr;
  float* gradients = nullptr;
  const uint8_t** frames = nullptr;
  float* ping = nullptr;
  float* conv1 = nullptr;
  float* conv2 = nullptr;
  float* conv3 = nullptr;
  float* fc1 = nullptr;
  float* grad_a = nullptr;
  float* grad_b = nullptr;
};

// The network's blocks, in plan order; plan() and bind() walk this one list.
void block_list(const NetworkConfig& config, const NetworkPhases& phases, BlockTargets* targets,
                BlockList& blocks) {
  const size_t batch = static_cast<size_t>(config.max_batch);
  const size_t parameters = Network::parameter_count(config.actions, config.history);
  blocks.set_phases(phases.parameters);
  blocks.add("parameters", parameters, &targets->parameters);
  if (config.trainable) {
    // Backward needs every activation of the last forward pass.
    blocks.set_phases(phases.gradients);
    blocks.add("gradients", parameters, &targets->gradients);
    blocks.set_phases(phases.activations);
    // conv1 reads the frames in place, forward and backward: their pointers, not a float copy.
    blocks.add("frames", batch * static_cast<size_t>(config.history), &targets->frames);
    blocks.add("conv1_out", batch * kConv1Out, &targets->conv1);
    blocks.add("conv2_out", batch * kConv2Out, &targets->conv2);
    blocks.add("conv3_out", batch * kConv3Out, &targets->conv3);
    blocks.add("fc1_out", batch * kFc1Out, &targets->fc1);
    blocks.set_phases(phases.backward);
    blocks.add("grad_a", batch * kGradAFloats, &targets->grad_a);
    blocks.add("grad_b", batch * kGradBFloats, &targets->grad_b);
  } else {
    // Inference keeps only what the next layer reads: two buffers, about 1 MB less at batch 32.
    blocks.set_phases(phases.activations);
    blocks.add("act_a", batch * kPingFloats, &targets->ping);
    blocks.add("act_b", batch * kPongFloats, &targets->conv1);
  }
}

void block_name(const char* prefix, const char* suffix, char (&name)[48]) {
  std::snprintf(name, sizeof(name), "%s.%s", prefix, suffix);
}

}  // namespace

size_t Network::parameter_count(int actions, int history) {
  size_t total = 0;
  for (int i = 0; i < kTensorCount; ++i)
    total += tensor(actions, history, i).count;
  return total;
}

Status Network::validate(const NetworkConfig& config) {
  if (config.max_batch < 1 || config.max_batch > kMaxBatch) {
    return Status::Error(StatusCode::kInvalidArgument, "network: max_batch %d not in [1, %d]",
                         config.max_batch, kMaxBatch);
  }
  if (config.actions < 1 || config.actions > kMaxActions) {
    return Status::Error(StatusCode::kInvalidArgument, "network: actions %d not in [1, %d]",
                         config.actions, kMaxActions);
  }
  if (config.history < 1 || config.history > kMaxHistory) {
    return Status::Error(StatusCode::kInvalidArgument, "network: history %d not in [1, %d]",
                         config.history, kMaxHistory);
  }
  return Status::Ok();
}

namespace {

// Shape and count of one tensor; offsets are the running sum of the counts before it.
ParameterTensor tensor_shape(int actions, int history, int index) {
  ParameterTensor t{};
  const int layer = index / 2;
  const bool bias = index % 2 == 1;
  t.name = kTensorNames[index];
  if (layer < kConvCount) {
    const ConvSpec spec = conv_spec(layer, history);
    if (bias) {
      t.rank = 1;
      t.shape[0] = spec.out_c;
    } else {
      t.rank = 4;
      t.shape[0] = spec.out_c;
      t.shape[1] = spec.kernel;
      t.shape[2] = spec.kernel;
      t.shape[3] = spec.in_c;
    }
  } else {
    const int out = layer == kConvCount ? kFc1Out : actions;
    const int in = layer == kConvCount ? kFc1In : kFc1Out;
    if (bias) {
      t.rank = 1;
      t.shape[0] = out;
    } else {
      t.rank = 2;
      t.shape[0] = out;
      t.shape[1] = in;
    }
  }
  t.count = 1;
  for (int d = 0; d < t.rank; ++d)
    t.count *= static_cast<size_t>(t.shape[d]);
  return t;
}

}  // namespace

ParameterTensor Network::tensor(int actions, int history, int index) {
  if (index < 0 || index >= kTensorCount) return ParameterTensor{};
  ParameterTensor t = tensor_shape(actions, history, index);
  // Dense, tensor after tensor. (With 4 actions every weight tensor happens to start on a
  // 64-byte boundary.)
  for (int i = 0; i < index; ++i)
    t.offset += tensor_shape(actions, history, i).count;
  return t;
}

void Network::plan(const NetworkConfig& config, const char* prefix, Plan& plan,
                   const NetworkPhases& phases) {
  Status status = validate(config);
  if (!status.ok()) {
    // Make the plan fail (a size overflow naming this network) rather than size a network that
    // bind() will refuse.
    char name[48];
    block_name(prefix, "invalid_config", name);
    plan.add_array(name, SIZE_MAX, 2);
    return;
  }
  BlockTargets targets;
  BlockList blocks(prefix);
  block_list(config, phases, &targets, blocks);
  blocks.plan(plan);
}

size_t Network::scratch_bytes(const NetworkConfig& config) {
  if (!validate(config).ok()) return 0;
  const int batch = config.max_batch;
  size_t bytes = 0;
  for (int layer = 0; layer < kConvCount; ++layer) {
    const kernels::Conv2dShape shape = conv_shape(layer, batch, config.history);
    // conv1 reads the u8 frames.
    bytes = max_size(bytes, layer == 0 ? kernels::f32_conv2d_forward_u8_scratch_bytes(shape)
                                       : kernels::f32_conv2d_forward_scratch_bytes(shape));
    if (config.trainable) {
      bytes =
          max_size(bytes, layer == 0 ? kernels::f32_conv2d_backward_filter_u8_scratch_bytes(shape)
                                     : kernels::f32_conv2d_backward_filter_scratch_bytes(shape));
      // conv1's input gradient is never computed.
      if (layer > 0) {
        bytes = max_size(bytes, kernels::f32_conv2d_backward_data_scratch_bytes(shape));
      }
    }
  }
  const int fc_in[2] = {kFc1In, kFc1Out};
  const int fc_out[2] = {kFc1Out, config.actions};
  for (int layer = 0; layer < 2; ++layer) {
    bytes = max_size(bytes, kernels::f32_gemm_scratch_bytes(
                                fc_forward_shape(batch, fc_in[layer], fc_out[layer])));
    if (config.trainable) {
      bytes = max_size(bytes, kernels::f32_gemm_scratch_bytes(
                                  fc_weight_grad_shape(batch, fc_in[layer], fc_out[layer])));
      bytes = max_size(bytes, kernels::f32_gemm_scratch_bytes(
                                  fc_input_grad_shape(batch, fc_in[layer], fc_out[layer])));
    }
  }
  return bytes;
}

Status Network::bind(const NetworkConfig& config, const char* prefix, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config));
  if (parameters_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "network %s: bound twice", prefix);
  }
  BlockTargets targets;
  BlockList blocks(prefix);
  block_list(config, NetworkPhases(), &targets, blocks);
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  config_ = config;
  parameters_ = targets.parameters;
  gradients_ = targets.gradients;
  if (config.trainable) {
    frames_ = targets.frames;
    conv1_out_ = targets.conv1;
    conv2_out_ = targets.conv2;
    conv3_out_ = targets.conv3;
    fc1_out_ = targets.fc1;
    grad_a_ = targets.grad_a;
    grad_b_ = targets.grad_b;
  } else {
    frames_ = nullptr;
    conv1_out_ = targets.conv1;
    conv2_out_ = targets.ping;
    conv3_out_ = targets.conv1;
    fc1_out_ = targets.ping;
  }
  last_batch_ = 0;
  ++generation_;
  // Arena memory is whatever was there before: zero it so that checksums of an uninitialised
  // network, and gradients before the first backward, are deterministic.
  const size_t parameters = parameter_count();
  std::memset(parameters_, 0, parameters * sizeof(float));
  if (gradients_ != nullptr) std::memset(gradients_, 0, parameters * sizeof(float));
  return Status::Ok();
}

void Network::initialise(Rng& rng) {
  if (parameters_ == nullptr) return;
  ++generation_;
  for (int layer = 0; layer < kLayerCount; ++layer) {
    const ParameterTensor weight = tensor(config_.actions, config_.history, 2 * layer);
    const ParameterTensor bias = tensor(config_.actions, config_.history, 2 * layer + 1);
    const bool output = layer == kLayerCount - 1;
    // Lasagne's HeUniform: std = gain / sqrt(fan_in), bound = sqrt(3) * std. fan_in is every
    // weight of one output unit: kh*kw*in_c for a conv, the input features for a dense layer.
    const double fan_in = static_cast<double>(weight.count) / static_cast<double>(bias.count);
    const double gain = output ? 0.1 : 1.0;
    const float bound = static_cast<float>(gain * std::sqrt(3.0 / fan_in));
    float* w = parameters_ + weight.offset;
    for (size_t i = 0; i < weight.count; ++i)
      w[i] = rng.uniform_float(-bound, bound);
    float* b = parameters_ + bias.offset;
    const float bias_value = output ? 0.01f : 0.1f;
    for (size_t i = 0; i < bias.count; ++i)
      b[i] = bias_value;
  }
}

Status Network::copy_parameters_from(const Network& source) {
  if (parameters_ == nullptr || source.parameters_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "network: copy between unbound networks");
  }
  if (source.config_.actions != config_.actions || source.config_.history != config_.history) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "network: copy from %d actions and %d frames into %d actions and %d "
                         "frames",
                         source.config_.actions, source.config_.history, config_.actions,
                         config_.history);
  }
  if (source.parameters_ != parameters_) {
    std::memcpy(parameters_, source.parameters_, parameter_count() * sizeof(float));
  }
  ++generation_;
  return Status::Ok();
}

}  // namespace rls::models
