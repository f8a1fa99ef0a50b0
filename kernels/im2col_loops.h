// The im2col and col2im loops, shared by the baseline build (im2col_scalar.cc) and the vector
// ones (im2col_avx2.cc, im2col_avx512.cc, im2col_neon.cc). A path supplies its copy, zero and add
// of short float runs as a `Runs` struct (VecRuns<V> below for the vector paths); everything here
// has internal linkage, so every instantiation is private to the file compiled with that ISA's
// flags (as in gemm_blocked.h). Every element is moved or added by the same operation in the same
// order on every path, so the results are the same bits.
// Only the files of kernels/ include it.
#pragma once

#include <cstddef>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {
namespace {

// Runs of a per-ISA vector type V (simd_avx2.h, simd_avx512.h, simd_neon.h): whole vectors, then
// one partial vector for the tail. A run is one kernel row, kernel_w * in_c floats: 8 for conv1,
// 128 for conv2, 192 for conv3, all whole AVX2 and NEON vectors. Moves are exact and the add is
// one addition per element, as the baseline's dst[i] += src[i].
template <typename V>
struct VecRuns {
  static void copy(float* dst, const float* src, int count) {
    int i = 0;
    for (; i + V::kLanes <= count; i += V::kLanes)
      V::store(dst + i, V::load(src + i));
    if (i < count) V::store_partial(dst + i, V::load_partial(src + i, count - i), count - i);
  }
  static void zero(float* dst, int count) {
    int i = 0;
    for (; i + V::kLanes <= count; i += V::kLanes)
      V::store(dst + i, V::zero());
    if (i < count) V::store_partial(dst + i, V::zero(), count - i);
  }
  static void add(float* dst, const float* src, int count) {
    int i = 0;
    for (; i + V::kLanes <= count; i += V::kLanes)
      V::store(dst + i, V::add(V::load(dst + i), V::load(src + i)));
    if (i < count) {
      const int n = count - i;
      V::store_partial(dst + i, V::add(V::load_partial(dst + i, n), V::load_partial(src + i, n)),
                       n);
    }
  }
};

template <typename Runs>
void im2col_loops(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                  int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  const int oh = s.out_h();
  const int ow = s.out_w();
  const int run = s.kernel_w * s.in_c;  // one kernel row: contiguous in the patch and the input
  const bool all_columns = col_begin == 0 && col_end == s.patch();
  // Columns that are whole kernel rows [ky_begin, ky_end) (a worker's share of the backward
  // filter pass) take the same fast path as all columns.
  const bool whole_rows = col_begin % run == 0 && col_end % run == 0;
  const int ky_begin = col_begin / run;
  const int ky_end = col_end / run;
  // One division for the first row, then the output position is stepped: the divisions cost as
  // much as the copies when a patch is 64 floats (conv1).
  int b = row_begin / (oh * ow);
  int oy = row_begin / ow % oh;
  int ox = row_begin % ow;
  for (int row = row_begin; row < row_end; ++row) {
    float* dst = out + static_cast<ptrdiff_t>(row - row_begin) * ldo;
    const int ix0 = ox * s.stride - s.pad;
    // Kernel columns that fall inside the image; the rest read the zero padding.
    const int kx_lo = ix0 < 0 ? -ix0 : 0;
    const int kx_hi = ix0 + s.kernel_w > s.in_w ? s.in_w - ix0 : s.kernel_w;
    const float* image = input + static_cast<ptrdiff_t>(b) * s.in_h * s.in_w * s.in_c;
    const int iy0 = oy * s.stride - s.pad;
    if (whole_rows && kx_lo == 0 && kx_hi == s.kernel_w && iy0 >= 0 && iy0 + s.kernel_h <= s.in_h) {
      // The whole patch inside the image (every row of an unpadded convolution), and the columns
      // whole kernel rows: one copy per kernel row.
      const float* src = image + (static_cast<ptrdiff_t>(iy0) * s.in_w + ix0) * s.in_c;
      const ptrdiff_t image_row = static_cast<ptrdiff_t>(s.in_w) * s.in_c;
      for (int ky = ky_begin; ky < ky_end; ++ky)
        Runs::copy(dst + (ky - ky_begin) * run, src + ky * image_row, run);
    } else {
      for (int ky = 0; ky < s.kernel_h; ++ky) {
        const int base = ky * run;
        const int iy = oy * s.stride - s.pad + ky;
        const bool empty = iy < 0 || iy >= s.in_h || kx_lo >= kx_hi;
        const float* src =
            empty ? nullptr : image + (static_cast<ptrdiff_t>(iy) * s.in_w + ix0 + kx_lo) * s.in_c;
        if (all_columns) {
          float* d = dst + base;
          if (empty) {
            Runs::zero(d, run);
            continue;
          }
          Runs::zero(d, kx_lo * s.in_c);
          Runs::copy(d + kx_lo * s.in_c, src, (kx_hi - kx_lo) * s.in_c);
          Runs::zero(d + kx_hi * s.in_c, (s.kernel_w - kx_hi) * s.in_c);
          continue;
        }
        if (base >= col_end || base + run <= col_begin) continue;
        // Patch offsets [off, off + len) clipped to the requested columns; from null is zeros.
        auto put = [&](int off, int len, const float* from) {
          const int lo = off > col_begin ? off : col_begin;
          const int hi = off + len < col_end ? off + len : col_end;
          if (lo >= hi) return;
          if (from == nullptr) {
            Runs::zero(dst + (lo - col_begin), hi - lo);
          } else {
            Runs::copy(dst + (lo - col_begin), from + (lo - off), hi - lo);
          }
        };
        if (empty) {
          put(base, run, nullptr);
          continue;
        }
        put(base, kx_lo * s.in_c, nullptr);
        put(base + kx_lo * s.in_c, (kx_hi - kx_lo) * s.in_c, src);
        put(base + kx_hi * s.in_c, (s.kernel_w - kx_hi) * s.in_c, nullptr);
      }
    }
    if (++ox == ow) {
      ox = 0;
      if (++oy == oh) {
        oy = 0;
        ++b;
      }
    }
  }
}

template <typename Runs>
void col2im_add_loops(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                      float* grad_input) {
  const int oh = s.out_h();
  const int ow = s.out_w();
  const int patch = s.patch();
  int b = row_begin / (oh * ow);
  int oy = row_begin / ow % oh;
  int ox = row_begin % ow;
  for (int row = row_begin; row < row_end; ++row) {
    const float* col = cols + static_cast<ptrdiff_t>(row - row_begin) * patch;
    const int ix0 = ox * s.stride - s.pad;
    const int kx_lo = ix0 < 0 ? -ix0 : 0;
    const int kx_hi = ix0 + s.kernel_w > s.in_w ? s.in_w - ix0 : s.kernel_w;
    if (kx_lo < kx_hi) {
      const int count = (kx_hi - kx_lo) * s.in_c;
      for (int ky = 0; ky < s.kernel_h; ++ky) {
        const int iy = oy * s.stride - s.pad + ky;
        if (iy < 0 || iy >= s.in_h) continue;
        float* dst = grad_input +
                     ((static_cast<ptrdiff_t>(b) * s.in_h + iy) * s.in_w + ix0 + kx_lo) * s.in_c;
        Runs::add(dst, col + (static_cast<ptrdiff_t>(ky) * s.kernel_w + kx_lo) * s.in_c, count);
      }
    }
    if (++ox == ow) {
      ox = 0;
      if (++oy == oh) {
        oy = 0;
        ++b;
      }
    }
  }
}

}  // namespace
}  // namespace rls::kernels::internal
