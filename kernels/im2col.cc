#include "kernels/im2col.h"

#include <cstddef>
#include <cstring>

namespace rls::kernels::internal {

void f32_im2col(const Conv2dShape& s, const float* input, int row_begin, int row_end, float* cols) {
  const int oh = s.out_h();
  const int ow = s.out_w();
  const int patch = s.patch();
  const size_t run = static_cast<size_t>(s.kernel_w) * s.in_c;  // one kernel row, contiguous
  for (int row = row_begin; row < row_end; ++row) {
    const int b = row / (oh * ow);
    const int oy = row / ow % oh;
    const int ox = row % ow;
    float* out = cols + static_cast<ptrdiff_t>(row - row_begin) * patch;
    const int ix0 = ox * s.stride - s.pad;
    const bool x_inside = ix0 >= 0 && ix0 + s.kernel_w <= s.in_w;
    for (int ky = 0; ky < s.kernel_h; ++ky) {
      const int iy = oy * s.stride - s.pad + ky;
      float* dst = out + static_cast<ptrdiff_t>(ky) * run;
      if (iy < 0 || iy >= s.in_h) {
        std::memset(dst, 0, run * sizeof(float));
        continue;
      }
      const float* src = input + (static_cast<ptrdiff_t>(b) * s.in_h + iy) * s.in_w * s.in_c;
      if (x_inside) {
        std::memcpy(dst, src + static_cast<ptrdiff_t>(ix0) * s.in_c, run * sizeof(float));
        continue;
      }
      for (int kx = 0; kx < s.kernel_w; ++kx) {
        const int ix = ix0 + kx;
        float* d = dst + static_cast<ptrdiff_t>(kx) * s.in_c;
        if (ix < 0 || ix >= s.in_w) {
          std::memset(d, 0, static_cast<size_t>(s.in_c) * sizeof(float));
        } else {
          std::memcpy(d, src + static_cast<ptrdiff_t>(ix) * s.in_c,
                      static_cast<size_t>(s.in_c) * sizeof(float));
        }
      }
    }
  }
}

void f32_col2im(const Conv2dShape& s, const float* cols, int batch_begin, int batch_end,
                float* grad_input) {
  const int oh = s.out_h();
  const int ow = s.out_w();
  const int patch = s.patch();
  const ptrdiff_t image = static_cast<ptrdiff_t>(s.in_h) * s.in_w * s.in_c;
  for (int b = batch_begin; b < batch_end; ++b) {
    float* gi = grad_input + b * image;
    std::memset(gi, 0, static_cast<size_t>(image) * sizeof(float));
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        const float* col = cols + ((static_cast<ptrdiff_t>(b) * oh + oy) * ow + ox) *
                                      static_cast<ptrdiff_t>(patch);
        for (int ky = 0; ky < s.kernel_h; ++ky) {
          const int iy = oy * s.stride - s.pad + ky;
          if (iy < 0 || iy >= s.in_h) continue;
          for (int kx = 0; kx < s.kernel_w; ++kx) {
            const int ix = ox * s.stride - s.pad + kx;
            if (ix < 0 || ix >= s.in_w) continue;
            float* dst = gi + (static_cast<ptrdiff_t>(iy) * s.in_w + ix) * s.in_c;
            const float* src = col + (static_cast<ptrdiff_t>(ky) * s.kernel_w + kx) * s.in_c;
            for (int ic = 0; ic < s.in_c; ++ic)
              dst[ic] += src[ic];
          }
        }
      }
    }
  }
}

}  // namespace rls::kernels::internal
