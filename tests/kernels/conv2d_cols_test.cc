// The training pair of conv2d entry points (a forward pass that keeps its im2col, a backward filter
// pass that reads it): the same bits as f32_conv2d_forward and f32_conv2d_backward_filter on every
// kernel path and worker count, the kept columns equal to a naive im2col written here, dW within
// the float error bound of the direct-loop reference (the bound of conv2d_test.cc), and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "conv2d_test_util.h"
#include "kernel_test_util.h"
#include "kernels/conv2d.h"
#include "kernels/kernel_path.h"
#include "runtime/heap_guard.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

using testing::absolute;
using testing::expect_within;
using testing::PathScope;
using testing::same_bits;
using testing::TestRng;

Conv2dShape make(int batch, int h, int w, int c, int out_c, int kh, int kw, int stride, int pad) {
  Conv2dShape s;
  s.batch = batch;
  s.in_h = h;
  s.in_w = w;
  s.in_c = c;
  s.out_c = out_c;
  s.kernel_h = kh;
  s.kernel_w = kw;
  s.stride = stride;
  s.pad = pad;
  return s;
}

int rows_of(const Conv2dShape& s) {
  return s.batch * s.out_h() * s.out_w();
}

// Row (b*out_h + oy)*out_w + ox, column (ky*kw + kx)*in_c + ic: the pixel under that patch
// position, or 0 where the patch hangs over the padding.
std::vector<float> naive_im2col(const Conv2dShape& s, const std::vector<float>& input) {
  std::vector<float> cols(static_cast<size_t>(rows_of(s)) * s.patch());
  size_t i = 0;
  for (int b = 0; b < s.batch; ++b)
    for (int oy = 0; oy < s.out_h(); ++oy)
      for (int ox = 0; ox < s.out_w(); ++ox)
        for (int ky = 0; ky < s.kernel_h; ++ky)
          for (int kx = 0; kx < s.kernel_w; ++kx)
            for (int ic = 0; ic < s.in_c; ++ic) {
              const int iy = oy * s.stride - s.pad + ky;
              const int ix = ox * s.stride - s.pad + kx;
              const bool inside = iy >= 0 && iy < s.in_h && ix >= 0 && ix < s.in_w;
              cols[i++] =
                  inside
                      ? input[((static_cast<size_t>(b) * s.in_h + iy) * s.in_w + ix) * s.in_c + ic]
                      : 0.0f;
            }
  return cols;
}

struct Data {
  std::vector<float> input, weights, bias, grad_output;
  Data(const Conv2dShape& s, uint64_t seed)
      : input(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c),
        weights(static_cast<size_t>(s.out_c) * s.patch()),
        bias(s.out_c),
        grad_output(static_cast<size_t>(rows_of(s)) * s.out_c) {
    TestRng rng(seed);
    testing::fill_uniform(rng, input);
    testing::fill_uniform(rng, weights);
    testing::fill_uniform(rng, bias);
    testing::fill_uniform(rng, grad_output);
  }
};

struct Results {
  std::vector<float> output, cols, grad_weights, grad_bias;
};

// A NaN-poisoned buffer of exactly `bytes`, at an address that is not 64-byte aligned.
struct Scratch {
  explicit Scratch(size_t bytes) : floats(bytes / sizeof(float) + 2, testing::quiet_nan()) {
    size = bytes;
  }
  void* data() { return reinterpret_cast<unsigned char*>(floats.data()) + 4; }
  std::vector<float> floats;
  size_t size;
};

// The existing entry points, each in the scratch its own query asks for.
Results run_plain(const Conv2dShape& s, const Data& d) {
  Results r;
  r.output.assign(static_cast<size_t>(rows_of(s)) * s.out_c, testing::quiet_nan());
  r.grad_weights.assign(d.weights.size(), testing::quiet_nan());
  r.grad_bias.assign(s.out_c, testing::quiet_nan());
  Scratch forward(f32_conv2d_forward_scratch_bytes(s));
  Status st = f32_conv2d_forward(s, d.input.data(), d.weights.data(), d.bias.data(), true,
                                 r.output.data(), forward.data(), forward.size);
  EXPECT_TRUE(st.ok()) << st.message();
  Scratch filter(f32_conv2d_backward_filter_scratch_bytes(s));
  st = f32_conv2d_backward_filter(s, d.input.data(), d.grad_output.data(), r.grad_weights.data(),
                                  r.grad_bias.data(), filter.data(), filter.size);
  EXPECT_TRUE(st.ok()) << st.message();
  return r;
}

// The training pair, each in the scratch its own query asks for, through a NaN-poisoned cols.
Results run_shared(const Conv2dShape& s, const Data& d) {
  Results r;
  r.output.assign(static_cast<size_t>(rows_of(s)) * s.out_c, testing::quiet_nan());
  r.cols.assign(f32_conv2d_cols_floats(s), testing::quiet_nan());
  r.grad_weights.assign(d.weights.size(), testing::quiet_nan());
  r.grad_bias.assign(s.out_c, testing::quiet_nan());
  float* cols = r.cols.empty() ? nullptr : r.cols.data();
  Scratch forward(f32_conv2d_forward_keep_cols_scratch_bytes(s));
  Status st = f32_conv2d_forward_keep_cols(s, d.input.data(), d.weights.data(), d.bias.data(), true,
                                           r.output.data(), cols, forward.data(), forward.size);
  EXPECT_TRUE(st.ok()) << st.message();
  Scratch filter(f32_conv2d_backward_filter_from_cols_scratch_bytes(s));
  // A 1x1 convolution keeps nothing: its input is its im2col.
  st = f32_conv2d_backward_filter_from_cols(s, cols != nullptr ? cols : d.input.data(),
                                            d.grad_output.data(), r.grad_weights.data(),
                                            r.grad_bias.data(), filter.data(), filter.size);
  EXPECT_TRUE(st.ok()) << st.message();
  return r;
}

void check_shape(const Conv2dShape& s, uint64_t seed) {
  SCOPED_TRACE(::testing::Message()
               << "batch=" << s.batch << " in=" << s.in_h << "x" << s.in_w << "x" << s.in_c
               << " out_c=" << s.out_c << " kernel=" << s.kernel_h << "x" << s.kernel_w
               << " stride=" << s.stride << " pad=" << s.pad);
  ASSERT_TRUE(conv2d_validate(s).ok());
  const Data d(s, seed);
  const bool pointwise = f32_conv2d_cols_floats(s) == 0;
  const std::vector<float> want_cols = pointwise ? std::vector<float>{} : naive_im2col(s, d.input);
  std::vector<float> want_dw(d.weights.size()), want_db(s.out_c), mag_dw(d.weights.size()),
      mag_db(s.out_c);
  ASSERT_TRUE(f32_conv2d_backward_filter_scalar(s, d.input.data(), d.grad_output.data(),
                                                want_dw.data(), want_db.data())
                  .ok());
  ASSERT_TRUE(f32_conv2d_backward_filter_scalar(s, absolute(d.input).data(),
                                                absolute(d.grad_output).data(), mag_dw.data(),
                                                mag_db.data())
                  .ok());
  for (KernelPath path : testing::paths_under_test()) {
    std::vector<float> first_dw;
    for (int workers = 1; workers <= 3; ++workers) {
      SCOPED_TRACE(::testing::Message() << kernel_path_name(path) << ", " << workers << " workers");
      PathScope scope(path, workers);
      const Results plain = run_plain(s, d);
      const Results shared = run_shared(s, d);
      EXPECT_TRUE(same_bits(shared.output, plain.output)) << "forward output";
      EXPECT_TRUE(same_bits(shared.cols, want_cols)) << "kept im2col";
      EXPECT_TRUE(same_bits(shared.grad_weights, plain.grad_weights)) << "grad_weights";
      EXPECT_TRUE(same_bits(shared.grad_bias, plain.grad_bias)) << "grad_bias";
      expect_within(shared.grad_weights, want_dw, mag_dw, testing::conv_gamma_for(rows_of(s)),
                    "grad_weights");
      expect_within(shared.grad_bias, want_db, mag_db, testing::conv_gamma_for(rows_of(s)),
                    "grad_bias");
      // Independent of the worker count, as the plain pass is.
      if (workers == 1) first_dw = shared.grad_weights;
      EXPECT_TRUE(same_bits(shared.grad_weights, first_dw)) << "grad_weights vs 1 worker";
      // The pair needs no im2col chunk buffer.
      if (!pointwise) {
        EXPECT_LT(f32_conv2d_forward_keep_cols_scratch_bytes(s),
                  f32_conv2d_forward_scratch_bytes(s));
        EXPECT_LT(f32_conv2d_backward_filter_from_cols_scratch_bytes(s),
                  f32_conv2d_backward_filter_scratch_bytes(s));
      }
    }
  }
}

// conv2d_test.cc's battery: random sizes, strides and padding (ragged channel counts, odd sides,
// 1x1 kernels among them).
TEST(Conv2dCols, RandomShapesGiveThePlainPassesBits) {
  TestRng rng(78);
  int cases = 0;
  while (cases < 40) {
    const int kh = rng.uniform_int(1, 5);
    const int kw = rng.uniform_int(1, 5);
    Conv2dShape s = make(rng.uniform_int(1, 3), rng.uniform_int(1, 14), rng.uniform_int(1, 14),
                         rng.uniform_int(1, 9), rng.uniform_int(1, 21), kh, kw,
                         rng.uniform_int(1, 4), rng.uniform_int(0, std::min(kh, kw) - 1));
    if (!conv2d_validate(s).ok()) continue;
    check_shape(s, 2000 + cases);
    ++cases;
  }
}

TEST(Conv2dCols, PaddedStridedAndPointwiseShapes) {
  check_shape(make(2, 7, 6, 3, 5, 3, 3, 1, 1), 11);
  check_shape(make(2, 8, 11, 1, 3, 5, 2, 3, 1), 13);
  check_shape(make(3, 13, 9, 7, 17, 4, 3, 2, 2), 14);
  check_shape(make(2, 5, 7, 3, 4, 1, 1, 1, 0), 15);  // the input is its own im2col
  check_shape(make(2, 5, 7, 3, 4, 1, 1, 2, 0), 16);  // 1x1 but strided: it is not
}

// The DQN's three layers at the training batch: several row chunks, uneven worker shares.
TEST(Conv2dCols, DqnLayersAtTrainingBatch) {
  check_shape(make(32, 84, 84, 1, 32, 8, 8, 4, 0), 21);
  check_shape(make(32, 20, 20, 32, 64, 4, 4, 2, 0), 22);
  check_shape(make(32, 9, 9, 64, 64, 3, 3, 1, 0), 23);
}

// Sized for one worker, run under a pool of two: the same bits, and no allocation.
TEST(Conv2dCols, OneWorkerScratchUnderAPoolAndNoAllocation) {
  const Conv2dShape s = make(4, 20, 20, 32, 64, 4, 4, 2, 0);
  const Data d(s, 31);
  Results one;
  size_t forward_bytes = 0, filter_bytes = 0;
  {
    PathScope scope(default_kernel_path(), 1);
    one = run_shared(s, d);
    forward_bytes = f32_conv2d_forward_keep_cols_scratch_bytes(s);
    filter_bytes = f32_conv2d_backward_filter_from_cols_scratch_bytes(s);
  }
  PathScope scope(default_kernel_path(), 2);
  Results two = one;
  for (std::vector<float>* v : {&two.output, &two.cols, &two.grad_weights, &two.grad_bias})
    std::fill(v->begin(), v->end(), testing::quiet_nan());
  std::vector<unsigned char> scratch(std::max(forward_bytes, filter_bytes));
  parallel_run(
      parallel_runner(), [](void*, int, int) {}, nullptr);
  const uint64_t before = heap_guard::allocation_count();
  ASSERT_TRUE(f32_conv2d_forward_keep_cols(s, d.input.data(), d.weights.data(), d.bias.data(), true,
                                           two.output.data(), two.cols.data(), scratch.data(),
                                           forward_bytes)
                  .ok());
  ASSERT_TRUE(f32_conv2d_backward_filter_from_cols(s, two.cols.data(), d.grad_output.data(),
                                                   two.grad_weights.data(), two.grad_bias.data(),
                                                   scratch.data(), filter_bytes)
                  .ok());
  EXPECT_EQ(heap_guard::allocation_count(), before);
  EXPECT_TRUE(same_bits(one.output, two.output));
  EXPECT_TRUE(same_bits(one.cols, two.cols));
  EXPECT_TRUE(same_bits(one.grad_weights, two.grad_weights));
  EXPECT_TRUE(same_bits(one.grad_bias, two.grad_bias));
}

TEST(Conv2dCols, BadArgumentsAreStatuses) {
  const Conv2dShape s = make(1, 6, 6, 2, 3, 3, 3, 1, 0);
  const Data d(s, 5);
  std::vector<float> y(static_cast<size_t>(rows_of(s)) * s.out_c), dw(d.weights.size());
  std::vector<float> cols(f32_conv2d_cols_floats(s));
  ASSERT_EQ(cols.size(), static_cast<size_t>(16 * 18));
  const size_t fwd = f32_conv2d_forward_keep_cols_scratch_bytes(s);
  const size_t bwd = f32_conv2d_backward_filter_from_cols_scratch_bytes(s);
  std::vector<unsigned char> scratch(std::max(fwd, bwd));

  Status st = f32_conv2d_forward_keep_cols(s, d.input.data(), d.weights.data(), nullptr, false,
                                           y.data(), nullptr, scratch.data(), fwd);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "conv2d forward keep cols: cols is null, need 288 floats"),
            nullptr)
      << st.message();
  st = f32_conv2d_forward_keep_cols(s, nullptr, d.weights.data(), nullptr, false, y.data(),
                                    cols.data(), scratch.data(), fwd);
  EXPECT_NE(std::strstr(st.message(), "input=null"), nullptr) << st.message();
  st = f32_conv2d_forward_keep_cols(s, d.input.data(), d.weights.data(), nullptr, false, y.data(),
                                    cols.data(), scratch.data(), fwd - 1);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "conv2d forward keep cols: scratch has "), nullptr)
      << st.message();
  st = f32_conv2d_forward_keep_cols(s, d.input.data(), d.weights.data(), nullptr, false, y.data(),
                                    cols.data(), nullptr, fwd);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "scratch is null, need "), nullptr) << st.message();

  st = f32_conv2d_backward_filter_from_cols(s, nullptr, d.grad_output.data(), dw.data(), nullptr,
                                            scratch.data(), bwd);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "conv2d backward filter from cols: null pointer (cols=null"),
            nullptr)
      << st.message();
  st = f32_conv2d_backward_filter_from_cols(s, cols.data(), d.grad_output.data(), nullptr, nullptr,
                                            scratch.data(), bwd);
  EXPECT_NE(std::strstr(st.message(), "grad_weights=null"), nullptr) << st.message();
  st = f32_conv2d_backward_filter_from_cols(s, cols.data(), d.grad_output.data(), dw.data(),
                                            nullptr, scratch.data(), bwd - 1);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "conv2d backward filter from cols: scratch has "), nullptr)
      << st.message();

  // A bad shape: every query is 0 and both calls refuse it.
  const Conv2dShape bad = make(1, 8, 8, 1, 1, 3, 3, 0, 0);
  EXPECT_EQ(f32_conv2d_cols_floats(bad), 0u);
  EXPECT_EQ(f32_conv2d_forward_keep_cols_scratch_bytes(bad), 0u);
  EXPECT_EQ(f32_conv2d_backward_filter_from_cols_scratch_bytes(bad), 0u);
  EXPECT_EQ(f32_conv2d_forward_keep_cols(bad, d.input.data(), d.weights.data(), nullptr, false,
                                         y.data(), cols.data(), scratch.data(), fwd)
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(f32_conv2d_backward_filter_from_cols(bad, cols.data(), d.grad_output.data(), dw.data(),
                                                 nullptr, scratch.data(), bwd)
                .code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace rls::kernels
