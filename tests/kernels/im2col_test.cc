// im2col and col2im on every kernel path against naive loops written from the definition (a patch
// row per output pixel, ordered [ky][kx][ic], zeros over the padding): both only move and add
// floats, so the check is exact equality, for whole rows and for the column ranges the backward
// filter pass asks for, on padded, strided and the DQN's own shapes. Then every path against the
// scalar functions (im2col_internal.h), bit for bit, on runs of every length 1..70 and more.
// im2col from uint8 planes against converting first and then im2col: the conversion written
// here as its definition, and the path's own f32_from_u8_stacks, both bit for bit.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "kernel_test_util.h"
#include "kernels/elementwise.h"
#include "kernels/im2col.h"
#include "kernels/im2col_internal.h"

namespace rls::kernels {
namespace {

using testing::PathScope;
using testing::TestRng;

// The patch value at (row, column) from the definition.
float patch_value(const Conv2dShape& s, const std::vector<float>& input, int row, int col) {
  const int ox = row % s.out_w(), oy = row / s.out_w() % s.out_h();
  const int b = row / (s.out_w() * s.out_h());
  const int ic = col % s.in_c, kx = col / s.in_c % s.kernel_w, ky = col / (s.in_c * s.kernel_w);
  const int iy = oy * s.stride - s.pad + ky, ix = ox * s.stride - s.pad + kx;
  if (iy < 0 || iy >= s.in_h || ix < 0 || ix >= s.in_w) return 0.0f;
  return input[((static_cast<size_t>(b) * s.in_h + iy) * s.in_w + ix) * s.in_c + ic];
}

const Conv2dShape kShapes[] = {
    {2, 84, 84, 1, 32, 8, 8, 4, 0},   // conv1 (8-float kernel rows)
    {2, 20, 20, 32, 64, 4, 4, 2, 0},  // conv2 (128-float kernel rows)
    {2, 9, 9, 64, 64, 3, 3, 1, 0},    // conv3 (192)
    {3, 7, 6, 3, 4, 3, 3, 1, 1},      // padding, 9-float rows (a masked tail)
    {1, 11, 13, 5, 2, 5, 3, 2, 2},    // padding wider than one pixel, odd sizes
    {2, 6, 6, 17, 3, 2, 2, 2, 1},     // 34-float rows: two vectors and a tail
};

TEST(Im2col, EveryPathGivesTheDefinitionExactly) {
  for (const Conv2dShape& s : kShapes) {
    SCOPED_TRACE(::testing::Message()
                 << s.in_h << "x" << s.in_w << "x" << s.in_c << " k" << s.kernel_h << "x"
                 << s.kernel_w << " s" << s.stride << " p" << s.pad);
    TestRng rng(static_cast<uint64_t>(s.in_c * 100 + s.kernel_w));
    std::vector<float> input(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    testing::fill_uniform(rng, input);
    const int rows = s.batch * s.out_h() * s.out_w();
    const int patch = s.patch();
    // All columns; one kernel row's worth (a backward filter worker's share); a ragged range.
    const int ranges[][2] = {
        {0, patch},
        {s.kernel_w * s.in_c, 2 * s.kernel_w * s.in_c < patch ? 2 * s.kernel_w * s.in_c : patch},
        {1, patch - 1 > 1 ? patch - 1 : patch}};
    for (KernelPath path : testing::paths_under_test()) {
      SCOPED_TRACE(kernel_path_name(path));
      PathScope scope(path, 1);
      for (const auto& range : ranges) {
        const int c0 = range[0], c1 = range[1];
        const int width = c1 - c0, ldo = width + 3;
        // Rows from an odd start, so the stepped position is checked from mid-image.
        const int r0 = rows > 7 ? 7 : 0;
        std::vector<float> out(static_cast<size_t>(rows - r0) * ldo, 99.0f);
        internal::f32_im2col(s, input.data(), r0, rows, c0, c1, out.data(), ldo);
        int wrong = 0;
        for (int r = r0; r < rows; ++r) {
          for (int c = 0; c < ldo; ++c) {
            const float want = c < width ? patch_value(s, input, r, c0 + c) : 99.0f;
            if (out[static_cast<size_t>(r - r0) * ldo + c] != want) ++wrong;
          }
        }
        EXPECT_EQ(wrong, 0) << "columns [" << c0 << ", " << c1 << ")";
      }
    }
  }
}

TEST(Col2im, EveryPathAddsEachPatchInRowOrder) {
  for (const Conv2dShape& s : kShapes) {
    SCOPED_TRACE(::testing::Message() << s.in_h << "x" << s.in_w << "x" << s.in_c << " k"
                                      << s.kernel_h << "x" << s.kernel_w);
    TestRng rng(static_cast<uint64_t>(s.in_c * 7 + s.kernel_h));
    const int rows = s.batch * s.out_h() * s.out_w();
    const int patch = s.patch();
    std::vector<float> cols(static_cast<size_t>(rows) * patch),
        start(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    testing::fill_uniform(rng, cols);
    testing::fill_uniform(rng, start);
    // The definition: every in-image patch element added to its input element, rows in order.
    std::vector<float> want = start;
    for (int r = 0; r < rows; ++r) {
      const int ox = r % s.out_w(), oy = r / s.out_w() % s.out_h();
      const int b = r / (s.out_w() * s.out_h());
      for (int c = 0; c < patch; ++c) {
        const int ic = c % s.in_c, kx = c / s.in_c % s.kernel_w, ky = c / (s.in_c * s.kernel_w);
        const int iy = oy * s.stride - s.pad + ky, ix = ox * s.stride - s.pad + kx;
        if (iy < 0 || iy >= s.in_h || ix < 0 || ix >= s.in_w) continue;
        want[((static_cast<size_t>(b) * s.in_h + iy) * s.in_w + ix) * s.in_c + ic] +=
            cols[static_cast<size_t>(r) * patch + c];
      }
    }
    for (KernelPath path : testing::paths_under_test()) {
      SCOPED_TRACE(kernel_path_name(path));
      PathScope scope(path, 1);
      std::vector<float> grad = start;
      // In two chunks, as the backward data pass adds them.
      const int split = rows / 3;
      internal::f32_col2im_add(s, cols.data(), 0, split, grad.data());
      internal::f32_col2im_add(s, cols.data() + static_cast<size_t>(split) * patch, split, rows,
                               grad.data());
      EXPECT_TRUE(testing::same_bits(grad, want));
    }
  }
}

// Shapes whose runs (kernel rows, kernel_w * in_c floats, and the parts of them inside the image
// kx * in_c) take every length 1..70 and a few longer ones: every tail of the 4-, 8- and 16-lane
// vectors, after none, one or several whole vectors.
std::vector<Conv2dShape> ragged_run_shapes() {
  std::vector<Conv2dShape> shapes;
  for (int in_c = 1; in_c <= 70; ++in_c) {
    // One kernel column, unpadded: runs of in_c. Three, padded, stride 2: runs of 3 in_c and,
    // at the edges, 2 in_c.
    shapes.push_back(Conv2dShape{2, 5, 4, in_c, 1, 2, 1, 1, 0});
    shapes.push_back(Conv2dShape{1, 5, 6, in_c, 1, 3, 3, 2, 1});
  }
  shapes.push_back(Conv2dShape{1, 6, 7, 97, 1, 2, 2, 1, 1});
  return shapes;
}

TEST(Im2col, EveryPathGivesTheScalarFunctionsBitsOnRaggedRuns) {
  for (const Conv2dShape& s : ragged_run_shapes()) {
    SCOPED_TRACE(::testing::Message() << s.in_h << "x" << s.in_w << "x" << s.in_c << " k"
                                      << s.kernel_h << "x" << s.kernel_w << " p" << s.pad);
    TestRng rng(static_cast<uint64_t>(s.in_c * 10 + s.kernel_w));
    std::vector<float> input(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    testing::fill_uniform(rng, input);
    input[input.size() / 2] = testing::quiet_nan();  // moved, not computed with: kept as it is
    input[input.size() / 3] = -0.0f;
    const int rows = s.batch * s.out_h() * s.out_w();
    const int patch = s.patch();
    const int run = s.kernel_w * s.in_c;
    // All columns; whole kernel rows; ragged ranges starting and ending inside runs.
    const int ranges[][2] = {{0, patch},
                             {run, patch},
                             {1, patch},
                             {s.in_c / 2, patch - (s.in_c + 1) / 3},
                             {patch / 2, patch / 2 + 1}};
    for (const auto& range : ranges) {
      const int c0 = range[0], c1 = range[1];
      if (c0 >= c1) continue;
      SCOPED_TRACE(::testing::Message() << "columns [" << c0 << ", " << c1 << ")");
      const int width = c1 - c0, ldo = width + 3;
      const int r0 = rows > 3 ? 3 : 0;
      std::vector<float> want(static_cast<size_t>(rows - r0) * ldo, 99.0f);
      internal::f32_im2col_scalar(s, input.data(), r0, rows, c0, c1, want.data(), ldo);
      for (KernelPath path : testing::paths_under_test()) {
        SCOPED_TRACE(kernel_path_name(path));
        PathScope scope(path, 1);
        std::vector<float> out(want.size(), 99.0f);  // the gaps between rows must survive
        internal::f32_im2col(s, input.data(), r0, rows, c0, c1, out.data(), ldo);
        EXPECT_TRUE(testing::same_bits(out, want));
      }
    }
  }
}

TEST(Col2im, EveryPathGivesTheScalarFunctionsBitsOnRaggedRuns) {
  for (const Conv2dShape& s : ragged_run_shapes()) {
    SCOPED_TRACE(::testing::Message() << s.in_h << "x" << s.in_w << "x" << s.in_c << " k"
                                      << s.kernel_h << "x" << s.kernel_w << " p" << s.pad);
    TestRng rng(static_cast<uint64_t>(s.in_c * 3 + s.kernel_h));
    const int rows = s.batch * s.out_h() * s.out_w();
    const int patch = s.patch();
    std::vector<float> cols(static_cast<size_t>(rows) * patch),
        start(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    testing::fill_uniform(rng, cols);
    testing::fill_uniform(rng, start);
    start[0] = -0.0f;
    cols[cols.size() / 2] = testing::quiet_nan();
    // Three chunks of rows, in order, as the backward data pass adds them.
    const int cuts[] = {0, rows / 3, rows - 1, rows};
    auto add_all = [&](void (*add)(const Conv2dShape&, const float*, int, int, float*),
                       std::vector<float>* grad) {
      for (int c = 0; c < 3; ++c) {
        add(s, cols.data() + static_cast<size_t>(cuts[c]) * patch, cuts[c], cuts[c + 1],
            grad->data());
      }
    };
    std::vector<float> want = start;
    add_all(internal::f32_col2im_add_scalar, &want);
    for (KernelPath path : testing::paths_under_test()) {
      SCOPED_TRACE(kernel_path_name(path));
      PathScope scope(path, 1);
      std::vector<float> grad = start;
      add_all(internal::f32_col2im_add, &grad);
      EXPECT_TRUE(testing::same_bits(grad, want));
    }
  }
}

// uint8 planes of a shape's input (channel c of image b is plane b * in_c + c) and the float
// NHWC input they stand for, converted here by the definition: float(byte) * scale.
struct U8Input {
  std::vector<std::vector<uint8_t>> bytes;
  std::vector<const uint8_t*> planes;
  std::vector<float> converted;
};

U8Input make_u8_input(const Conv2dShape& s, TestRng& rng, float scale) {
  U8Input in;
  const size_t pixels = static_cast<size_t>(s.in_h) * s.in_w;
  in.bytes.resize(static_cast<size_t>(s.batch) * s.in_c);
  for (auto& plane : in.bytes) {
    plane.resize(pixels);
    for (uint8_t& byte : plane)
      byte = static_cast<uint8_t>(rng.uniform_int(0, 255));
  }
  // The extremes, so 0 and 255 are converted too.
  in.bytes.front().front() = 0;
  in.bytes.back().back() = 255;
  for (const auto& plane : in.bytes)
    in.planes.push_back(plane.data());
  in.converted.resize(static_cast<size_t>(s.batch) * pixels * s.in_c);
  for (int b = 0; b < s.batch; ++b) {
    for (size_t p = 0; p < pixels; ++p) {
      for (int c = 0; c < s.in_c; ++c) {
        const uint8_t byte = in.bytes[static_cast<size_t>(b) * s.in_c + c][p];
        in.converted[(static_cast<size_t>(b) * pixels + p) * s.in_c + c] =
            static_cast<float>(byte) * scale;
      }
    }
  }
  return in;
}

// The shapes above, conv1 on history stacks of 2, 3, 4 and 8 frames, and the ragged runs.
std::vector<Conv2dShape> u8_shapes() {
  std::vector<Conv2dShape> shapes(std::begin(kShapes), std::end(kShapes));
  for (int frames : {2, 3, 4, 8})
    shapes.push_back(Conv2dShape{2, 84, 84, frames, 32, 8, 8, 4, 0});
  for (const Conv2dShape& s : ragged_run_shapes())
    shapes.push_back(s);
  return shapes;
}

TEST(Im2colU8, EveryPathGivesTheBitsOfConvertingThenIm2col) {
  const float scales[] = {1.0f / 255.0f, 0.37f};
  for (const Conv2dShape& s : u8_shapes()) {
    SCOPED_TRACE(::testing::Message()
                 << s.in_h << "x" << s.in_w << "x" << s.in_c << " k" << s.kernel_h << "x"
                 << s.kernel_w << " s" << s.stride << " p" << s.pad);
    for (float scale : scales) {
      SCOPED_TRACE(::testing::Message() << "scale " << scale);
      TestRng rng(static_cast<uint64_t>(s.in_c * 31 + s.kernel_w * 7 + s.in_h));
      const U8Input in = make_u8_input(s, rng, scale);
      const U8Planes planes{in.planes.data(), scale};
      const int rows = s.batch * s.out_h() * s.out_w();
      const int patch = s.patch();
      const int run = s.kernel_w * s.in_c;
      // All columns; whole kernel rows; ragged ranges starting and ending inside runs and pixels.
      const int ranges[][2] = {{0, patch},
                               {run, patch},
                               {1, patch},
                               {s.in_c / 2, patch - (s.in_c + 1) / 3},
                               {patch / 2, patch / 2 + 1}};
      for (const auto& range : ranges) {
        const int c0 = range[0], c1 = range[1];
        if (c0 >= c1) continue;
        SCOPED_TRACE(::testing::Message() << "columns [" << c0 << ", " << c1 << ")");
        const int width = c1 - c0, ldo = width + 3;
        const int r0 = rows > 7 ? 7 : 0;
        std::vector<float> want(static_cast<size_t>(rows - r0) * ldo, 99.0f);
        internal::f32_im2col_scalar(s, in.converted.data(), r0, rows, c0, c1, want.data(), ldo);
        for (KernelPath path : testing::paths_under_test()) {
          SCOPED_TRACE(kernel_path_name(path));
          PathScope scope(path, 1);
          std::vector<float> out(want.size(), 99.0f);  // the gaps between rows must survive
          internal::f32_im2col_u8(s, planes, r0, rows, c0, c1, out.data(), ldo);
          EXPECT_TRUE(testing::same_bits(out, want));
          if (s.in_c > kMaxStackChannels) continue;
          // The path's own two steps: its frame conversion, then its im2col.
          std::vector<float> staged(in.converted.size(), testing::quiet_nan());
          ASSERT_TRUE(f32_from_u8_stacks(s.batch, s.in_c, static_cast<size_t>(s.in_h) * s.in_w,
                                         in.planes.data(), scale, staged.data())
                          .ok());
          std::vector<float> two_steps(want.size(), 99.0f);
          internal::f32_im2col(s, staged.data(), r0, rows, c0, c1, two_steps.data(), ldo);
          EXPECT_TRUE(testing::same_bits(out, two_steps));
        }
      }
    }
  }
}

}  // namespace
}  // namespace rls::kernels
