// The baseline im2col/col2im (any CPU): im2col_loops.h with plain moves.
#include <cstdint>
#include <cstring>

#include "kernels/im2col_internal.h"
#include "kernels/im2col_loops.h"

namespace rls::kernels::internal {
namespace {

struct BaselineRuns {
  // Runs are short (a kernel row of a 1-channel input is 8 floats): a plain loop makes the
  // compiler add an overlap check and a scalar tail to every call, which cost more than the
  // copy (as measured on conv1's im2col). Fixed-size memcpy compiles to plain moves.
  static void copy(float* dst, const float* src, int count) {
    if (count == 8) {  // the DQN's conv1 (8x8 kernel, one channel): its whole row in two moves
      std::memcpy(dst, src, 8 * sizeof(float));
      return;
    }
    int i = 0;
    for (; i + 8 <= count; i += 8)
      std::memcpy(dst + i, src + i, 8 * sizeof(float));
    for (; i + 4 <= count; i += 4)
      std::memcpy(dst + i, src + i, 4 * sizeof(float));
    for (; i < count; ++i)
      dst[i] = src[i];
  }
  static void zero(float* dst, int count) {
    if (count > 0) std::memset(dst, 0, static_cast<size_t>(count) * sizeof(float));
  }
  static void add(float* dst, const float* src, int count) {
    for (int i = 0; i < count; ++i)
      dst[i] += src[i];
  }
  // f32_from_u8_scalar's operation (elementwise_scalar.cc), element by element.
  static void convert(float* dst, const uint8_t* src, float scale, int count) {
    for (int i = 0; i < count; ++i)
      dst[i] = static_cast<float>(src[i]) * scale;
  }
};

}  // namespace

void f32_im2col_scalar(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                       int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_loops<BaselineRuns>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_im2col_u8_scalar(const Conv2dShape& s, const U8Planes& input, int row_begin, int row_end,
                          int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_u8_loops<BaselineRuns>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_col2im_add_scalar(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                           float* grad_input) {
  col2im_add_loops<BaselineRuns>(s, cols, row_begin, row_end, grad_input);
}

}  // namespace rls::kernels::internal
