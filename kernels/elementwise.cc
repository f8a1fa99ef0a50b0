// The elementwise kernels' argument checks, their split over the worker pool and the choice of
// path. The loops that show in a training step's profile (the frame conversion, the ReLU mask,
// the bias gradients' column sums, the optimiser's update) and the bias/ReLU of a layer's output
// have vector versions on every path that compute the scalar loops' bits (elementwise_loops.h);
// the optimiser's update and the ReLU mask are split over the worker pool, each element owned
// by one worker.
#include "kernels/elementwise.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/elementwise_internal.h"
#include "kernels/kernel_table.h"
#include "kernels/work_share.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

Status bad_matrix(const char* what, int rows, int cols) {
  return Status::Error(StatusCode::kInvalidArgument, "%s: sizes must be positive (rows=%d cols=%d)",
                       what, rows, cols);
}

Status null_pointer(const char* what, const char* name) {
  return Status::Error(StatusCode::kInvalidArgument, "%s: %s is null", what, name);
}

struct RmsPropJob {
  size_t count;
  float lr, rho, epsilon;
  float* p;
  const float* grad;
  float* g;
  float* g2;
  const KernelTable* kernels;  // read on the calling thread: every worker runs the same path
};

// Worker w of n takes a contiguous range, cut at multiples of 16 elements (one cache line).
void line_range(size_t count, int worker, int workers, size_t* begin, size_t* end) {
  const internal::Share<size_t> lines = internal::equal_share((count + 15) / 16, worker, workers);
  *begin = lines.begin * 16;
  *end = lines.end * 16 < count ? lines.end * 16 : count;
}

void rmsprop_task(void* context, int worker, int workers) {
  const RmsPropJob& j = *static_cast<const RmsPropJob*>(context);
  size_t begin, end;
  line_range(j.count, worker, workers, &begin, &end);
  if (begin >= end) return;
  j.kernels->centred_rmsprop.fn(end - begin, j.lr, j.rho, j.epsilon, j.p + begin, j.grad + begin,
                                j.g + begin, j.g2 + begin);
}

// Below this many elements a second worker's wake-up costs more than its half of the loop.
constexpr size_t kMinParallelParameters = size_t{1} << 16;

struct FramesJob {
  int frames;
  size_t count;
  const uint8_t* const* in;
  float scale;
  float* out;
  const KernelTable* kernels;  // read on the calling thread: every worker runs the same path
};

// Whole frames per worker.
void frames_task(void* context, int worker, int workers) {
  const FramesJob& j = *static_cast<const FramesJob*>(context);
  const internal::Share<int> frames = internal::equal_share(j.frames, worker, workers);
  for (int f = frames.begin; f < frames.end; ++f)
    j.kernels->from_u8.fn(j.count, j.in[f], j.scale, j.out + static_cast<size_t>(f) * j.count);
}

struct StacksJob {
  int stacks, channels;
  size_t pixels;
  const uint8_t* const* in;
  float scale;
  float* out;
  const KernelTable* kernels;  // read on the calling thread: every worker runs the same path
};

constexpr size_t kStackBlock = 256;

// dst[p * C + c] = block[c][p]: a copy, so the same bits whatever the compiler makes of it. A
// channel count known here lets the compiler turn the loop into shuffles.
template <size_t C>
void interleave(const float (*block)[kStackBlock], size_t n, float* dst) {
  for (size_t p = 0; p < n; ++p) {
    for (size_t c = 0; c < C; ++c)
      dst[p * C + c] = block[c][p];
  }
}

void interleave_any(const float (*block)[kStackBlock], size_t channels, size_t n, float* dst) {
  switch (channels) {
    case 2:
      return interleave<2>(block, n, dst);
    case 4:
      return interleave<4>(block, n, dst);
    case 8:
      return interleave<8>(block, n, dst);
    default:
      for (size_t p = 0; p < n; ++p) {
        for (size_t c = 0; c < channels; ++c)
          dst[p * channels + c] = block[c][p];
      }
  }
}

// Whole stacks per worker. Each frame is converted a block at a time by the path's own loop (the
// same bits as one frame's conversion), then the block's channels are interleaved from L1.
void stacks_task(void* context, int worker, int workers) {
  const StacksJob& j = *static_cast<const StacksJob*>(context);
  alignas(64) float block[kMaxStackChannels][kStackBlock];
  const internal::Share<int> stacks = internal::equal_share(j.stacks, worker, workers);
  const size_t channels = static_cast<size_t>(j.channels);
  for (int s = stacks.begin; s < stacks.end; ++s) {
    const uint8_t* const* frames = j.in + static_cast<size_t>(s) * channels;
    float* out = j.out + static_cast<size_t>(s) * j.pixels * channels;
    for (size_t begin = 0; begin < j.pixels; begin += kStackBlock) {
      const size_t n = j.pixels - begin < kStackBlock ? j.pixels - begin : kStackBlock;
      for (size_t c = 0; c < channels; ++c)
        j.kernels->from_u8.fn(n, frames[c] + begin, j.scale, block[c]);
      interleave_any(block, channels, n, out + begin * channels);
    }
  }
}

struct ReluBackwardJob {
  size_t count;
  const float* output;
  float* grad;
  const KernelTable* kernels;  // read on the calling thread: every worker runs the same path
};

// Each element is masked by one worker, by the same test on every path.
void relu_backward_task(void* context, int worker, int workers) {
  const ReluBackwardJob& j = *static_cast<const ReluBackwardJob*>(context);
  size_t begin, end;
  line_range(j.count, worker, workers, &begin, &end);
  if (begin >= end) return;
  j.kernels->relu_backward.fn(end - begin, j.output + begin, j.grad + begin);
}

}  // namespace

Status f32_centred_rmsprop_step(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2) {
  if (count == 0) return Status::Ok();
  if (p == nullptr || grad == nullptr || g == nullptr || g2 == nullptr) {
    return null_pointer("f32_centred_rmsprop_step", "a parameter, gradient or state array");
  }
  RmsPropJob job{count, lr, rho, epsilon, p, grad, g, g2, &kernel_table()};
  if (count < kMinParallelParameters) {
    rmsprop_task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), rmsprop_task, &job);
  }
  return Status::Ok();
}

Status f32_from_u8(size_t count, const uint8_t* in, float scale, float* out) {
  if (count == 0) return Status::Ok();
  if (in == nullptr) return null_pointer("f32_from_u8", "in");
  if (out == nullptr) return null_pointer("f32_from_u8", "out");
  kernel_table().from_u8.fn(count, in, scale, out);
  return Status::Ok();
}

Status f32_from_u8_frames(int frames, size_t count, const uint8_t* const* in, float scale,
                          float* out) {
  if (frames < 0) {
    return Status::Error(StatusCode::kInvalidArgument, "f32_from_u8_frames: frames=%d", frames);
  }
  if (frames == 0 || count == 0) return Status::Ok();
  if (in == nullptr) return null_pointer("f32_from_u8_frames", "in");
  if (out == nullptr) return null_pointer("f32_from_u8_frames", "out");
  for (int f = 0; f < frames; ++f) {
    if (in[f] == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "f32_from_u8_frames: frame %d is null", f);
    }
  }
  FramesJob job{frames, count, in, scale, out, &kernel_table()};
  if (static_cast<size_t>(frames) * count < kMinParallelParameters) {
    frames_task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), frames_task, &job);
  }
  return Status::Ok();
}

Status f32_from_u8_stacks(int stacks, int channels, size_t pixels, const uint8_t* const* in,
                          float scale, float* out) {
  if (stacks < 0 || channels < 1 || channels > kMaxStackChannels) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "f32_from_u8_stacks: stacks=%d channels=%d (channels 1..%d)", stacks,
                         channels, kMaxStackChannels);
  }
  if (channels == 1) return f32_from_u8_frames(stacks, pixels, in, scale, out);
  if (stacks == 0 || pixels == 0) return Status::Ok();
  if (in == nullptr) return null_pointer("f32_from_u8_stacks", "in");
  if (out == nullptr) return null_pointer("f32_from_u8_stacks", "out");
  for (int f = 0; f < stacks * channels; ++f) {
    if (in[f] == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "f32_from_u8_stacks: frame %d is null", f);
    }
  }
  StacksJob job{stacks, channels, pixels, in, scale, out, &kernel_table()};
  if (static_cast<size_t>(stacks) * channels * pixels < kMinParallelParameters) {
    stacks_task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), stacks_task, &job);
  }
  return Status::Ok();
}

Status f32_bias_relu(int rows, int cols, const float* bias, bool relu, float* data) {
  if (rows <= 0 || cols <= 0) return bad_matrix("f32_bias_relu", rows, cols);
  if (data == nullptr) return null_pointer("f32_bias_relu", "data");
  kernel_table().bias_relu.fn(rows, cols, bias, relu, data);
  return Status::Ok();
}

Status f32_relu_backward(size_t count, const float* output, float* grad) {
  if (count == 0) return Status::Ok();
  if (output == nullptr) return null_pointer("f32_relu_backward", "output");
  if (grad == nullptr) return null_pointer("f32_relu_backward", "grad");
  ReluBackwardJob job{count, output, grad, &kernel_table()};
  // conv1's mask is 409,600 elements a step: worth both workers, as the optimiser's update is.
  if (count < kMinParallelParameters) {
    relu_backward_task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), relu_backward_task, &job);
  }
  return Status::Ok();
}

Status f32_column_sum(int rows, int cols, const float* grad, float* grad_bias) {
  if (rows <= 0 || cols <= 0) return bad_matrix("f32_column_sum", rows, cols);
  if (grad == nullptr) return null_pointer("f32_column_sum", "grad");
  if (grad_bias == nullptr) return null_pointer("f32_column_sum", "grad_bias");
  kernel_table().column_sum.fn(rows, cols, grad, grad_bias);
  return Status::Ok();
}

Status f32_row_max_argmax(int rows, int cols, const float* data, float* max_out,
                          int32_t* argmax_out) {
  if (rows <= 0 || cols <= 0) return bad_matrix("f32_row_max_argmax", rows, cols);
  if (data == nullptr) return null_pointer("f32_row_max_argmax", "data");
  if (max_out == nullptr) return null_pointer("f32_row_max_argmax", "max_out");
  for (int r = 0; r < rows; ++r) {
    const float* row = data + static_cast<ptrdiff_t>(r) * cols;
    float best = row[0];
    int32_t index = 0;
    for (int c = 1; c < cols; ++c) {
      // Strictly greater keeps the first maximum (ties go to the lower action).
      if (row[c] > best) {
        best = row[c];
        index = c;
      }
    }
    max_out[r] = best;
    if (argmax_out != nullptr) argmax_out[r] = index;
  }
  return Status::Ok();
}

Status f32_huber_td(int batch, int actions, const float* q, const int32_t* action,
                    const float* target, float delta, float* grad_q, float* loss_sum,
                    float* half_squared_sum) {
  if (batch <= 0 || actions <= 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "f32_huber_td: sizes must be positive (batch=%d actions=%d)", batch,
                         actions);
  }
  if (q == nullptr) return null_pointer("f32_huber_td", "q");
  if (action == nullptr) return null_pointer("f32_huber_td", "action");
  if (target == nullptr) return null_pointer("f32_huber_td", "target");
  if (!(delta > 0.0f)) {
    return Status::Error(StatusCode::kInvalidArgument, "f32_huber_td: delta=%g must be positive",
                         static_cast<double>(delta));
  }
  for (int b = 0; b < batch; ++b) {
    if (action[b] < 0 || action[b] >= actions) {
      return Status::Error(StatusCode::kOutOfRange, "f32_huber_td: action[%d]=%d outside [0, %d)",
                           b, static_cast<int>(action[b]), actions);
    }
  }
  // Sums in double: cheap for one batch, and the adaptive target rule compares the sum with a
  // small threshold (0.02), where float rounding of 32 terms should not decide a target copy.
  double loss = 0.0;
  double half_squared = 0.0;
  for (int b = 0; b < batch; ++b) {
    const float d = q[static_cast<ptrdiff_t>(b) * actions + action[b]] - target[b];
    const float ad = std::fabs(d);
    half_squared += 0.5 * static_cast<double>(d) * d;
    float g;
    if (ad <= delta) {
      loss += 0.5 * static_cast<double>(d) * d;
      g = d;
    } else {
      loss += static_cast<double>(delta) * (ad - 0.5 * static_cast<double>(delta));
      g = d > 0.0f ? delta : -delta;
    }
    if (grad_q != nullptr) {
      float* row = grad_q + static_cast<ptrdiff_t>(b) * actions;
      for (int a = 0; a < actions; ++a)
        row[a] = 0.0f;
      row[action[b]] = g;
    }
  }
  if (loss_sum != nullptr) *loss_sum = static_cast<float>(loss);
  if (half_squared_sum != nullptr) *half_squared_sum = static_cast<float>(half_squared);
  return Status::Ok();
}

}  // namespace rls::kernels
