#include "tools/bench/conv_cases.h"

#include <cstdint>
#include <cstdio>
#include <cstring>

#include "kernels/conv2d.h"
#include "kernels/kernel_path.h"
#include "tools/bench/gemm_cases.h"

namespace rls::tools::bench {
namespace {

// The _u8 passes are conv1's as the network calls them, on the frames' bytes; conv1's f32 passes
// stay beside them, timed as before, to show what converting in im2col costs.
enum class Pass { kForward, kBackwardData, kBackwardFilter, kForwardU8, kBackwardFilterU8 };

const char* case_name(int layer, Pass pass) {
  static const char* const kNames[3][5] = {
      {"conv1.forward", "conv1.backward_data", "conv1.backward_filter", "conv1.forward_u8",
       "conv1.bwd_filter_u8"},
      {"conv2.forward", "conv2.backward_data", "conv2.backward_filter", "", ""},
      {"conv3.forward", "conv3.backward_data", "conv3.backward_filter", "", ""}};
  return kNames[layer][static_cast<int>(pass)];
}

size_t scratch_for(const kernels::Conv2dShape& s, Pass pass) {
  switch (pass) {
    case Pass::kForward:
      return kernels::f32_conv2d_forward_scratch_bytes(s);
    case Pass::kBackwardData:
      return kernels::f32_conv2d_backward_data_scratch_bytes(s);
    case Pass::kBackwardFilter:
      return kernels::f32_conv2d_backward_filter_scratch_bytes(s);
    case Pass::kForwardU8:
      return kernels::f32_conv2d_forward_u8_scratch_bytes(s);
    case Pass::kBackwardFilterU8:
      return kernels::f32_conv2d_backward_filter_u8_scratch_bytes(s);
  }
  return 0;
}

}  // namespace

bool run_conv_cases(const TimingOptions& options, int history, ParallelRunner* pool,
                    std::vector<ConvResult>* results) {
  Rng rng(43, 7);
  for (int layer = 0; layer < 3; ++layer) {
    const kernels::Conv2dShape s = dqn_conv_shape(layer, 32, history);
    const size_t in = static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c;
    const size_t out = static_cast<size_t>(s.batch) * s.out_h() * s.out_w() * s.out_c;
    const size_t weights = static_cast<size_t>(s.out_c) * s.patch();
    AlignedBuffer input(in * sizeof(float)), grad_output(out * sizeof(float));
    AlignedBuffer w(weights * sizeof(float)), bias(s.out_c * sizeof(float));
    fill_uniform(input.floats(), in, rng);
    fill_uniform(grad_output.floats(), out, rng);
    fill_uniform(w.floats(), weights, rng);
    fill_uniform(bias.floats(), s.out_c, rng);
    // conv1's frames: one plane of bytes per image and channel.
    const size_t pixels = static_cast<size_t>(s.in_h) * s.in_w;
    std::vector<uint8_t> frame_bytes(static_cast<size_t>(s.batch) * s.in_c * pixels);
    for (uint8_t& byte : frame_bytes)
      byte = static_cast<uint8_t>(rng.uniform_below(256));
    std::vector<const uint8_t*> planes(static_cast<size_t>(s.batch) * s.in_c);
    for (size_t i = 0; i < planes.size(); ++i)
      planes[i] = frame_bytes.data() + i * pixels;
    const kernels::U8Planes frames{planes.data(), 1.0f / 255.0f};
    const Pass passes[5] = {Pass::kForward, Pass::kBackwardData, Pass::kBackwardFilter,
                            Pass::kForwardU8, Pass::kBackwardFilterU8};
    for (Pass pass : passes) {
      // The network never asks for conv1's input gradient (the input is the frame).
      if (layer == 0 && pass == Pass::kBackwardData) continue;
      const bool from_u8 = pass == Pass::kForwardU8 || pass == Pass::kBackwardFilterU8;
      if (from_u8 && layer != 0) continue;
      ConvResult r;
      r.name = case_name(layer, pass);
      r.gflop =
          2.0 * s.batch * s.out_h() * s.out_w() * static_cast<double>(s.patch()) * s.out_c * 1e-9;
      const bool forward = pass == Pass::kForward || pass == Pass::kForwardU8;
      const size_t result_floats =
          forward ? out : (pass == Pass::kBackwardData ? in : weights + s.out_c);
      AlignedBuffer result[2] = {AlignedBuffer(result_floats * sizeof(float)),
                                 AlignedBuffer(result_floats * sizeof(float))};
      for (int t = 0; t < 2; ++t) {
        kernels::set_parallel_runner(t == 0 ? nullptr : pool);
        const size_t scratch_bytes = scratch_for(s, pass);
        AlignedBuffer scratch(scratch_bytes);
        float* dst = result[t].floats();
        Status status;
        bool ok = false;
        const Timing timing = time_median(
            options,
            [&] {
              switch (pass) {
                case Pass::kForward:
                  status = kernels::f32_conv2d_forward(s, input.floats(), w.floats(), bias.floats(),
                                                       true, dst, scratch.data(), scratch_bytes);
                  break;
                case Pass::kBackwardData:
                  status = kernels::f32_conv2d_backward_data(s, grad_output.floats(), w.floats(),
                                                             dst, scratch.data(), scratch_bytes);
                  break;
                case Pass::kBackwardFilter:
                  status = kernels::f32_conv2d_backward_filter(
                      s, input.floats(), grad_output.floats(), dst, dst + weights, scratch.data(),
                      scratch_bytes);
                  break;
                case Pass::kForwardU8:
                  status = kernels::f32_conv2d_forward_u8(s, frames, w.floats(), bias.floats(),
                                                          true, dst, scratch.data(), scratch_bytes);
                  break;
                case Pass::kBackwardFilterU8:
                  status = kernels::f32_conv2d_backward_filter_u8(s, frames, grad_output.floats(),
                                                                  dst, dst + weights,
                                                                  scratch.data(), scratch_bytes);
                  break;
              }
              return status.ok();
            },
            &ok);
        if (!ok) {
          kernels::set_parallel_runner(nullptr);
          std::fprintf(stderr, "rlshape-bench: %s: %s\n", r.name, status.message());
          return false;
        }
        r.ms[t] = timing.median_ms;
        r.gflops[t] = r.gflop / (timing.median_ms * 1e-3);
      }
      kernels::set_parallel_runner(nullptr);
      r.threads_identical =
          std::memcmp(result[0].data(), result[1].data(), result_floats * sizeof(float)) == 0;
      results->push_back(r);
    }
  }
  return true;
}

}  // namespace rls::tools::bench
