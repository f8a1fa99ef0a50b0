// The im2col and col2im loops, shared by the baseline build (im2col_scalar.cc) and the vector
// ones (im2col_avx2.cc, im2col_avx512.cc, im2col_neon.cc). A path supplies its copy, zero and add
// of short float runs and its conversion of a byte run to floats as a `Runs` struct (VecRuns<V>
// below for the vector paths); everything here has internal linkage, so every instantiation is
// private to the file compiled with that ISA's flags (as in gemm_blocked.h). Every element is
// moved, converted or added by the same operation in the same order on every path, so the
// results are the same bits.
// im2col reads either a float NHWC tensor or uint8 planes (U8Planes, conv2d.h), through a source
// that copies a run of one image's NHWC elements: the loops that pick the runs are the same.
// Only the files of kernels/ include it.
#pragma once

#include <cstddef>
#include <cstdint>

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
  // dst[i] = float(src[i]) * scale: an exact widening, then one multiply, as f32_from_u8's loop
  // (elementwise_loops.h) does it.
  static void convert(float* dst, const uint8_t* src, float scale, int count) {
    const typename V::Reg s = V::set1(scale);
    int i = 0;
    for (; i + V::kLanes <= count; i += V::kLanes)
      V::store(dst + i, V::mul(V::from_u8(src + i), s));
    if (i < count) {
      const int n = count - i;
      V::store_partial(dst + i, V::mul(V::from_u8_partial(src + i, n), s), n);
    }
  }
};

// A float NHWC input: image b's elements from input + b * image_floats.
template <typename Runs>
struct F32Source {
  const float* input;
  ptrdiff_t image_floats;
  // dst[0, count) = image b's NHWC elements [offset, offset + count).
  void copy(float* dst, int b, ptrdiff_t offset, int count) const {
    Runs::copy(dst, input + b * image_floats + offset, count);
  }
};

// uint8 planes: image b's channel c is planes[b * channels + c]. One channel is one byte run per
// run of floats; more channels interleave their planes, element by element, with the same
// conversion.
template <typename Runs>
struct U8PlanesSource {
  const uint8_t* const* planes;
  float scale;
  int channels;
  void copy(float* dst, int b, ptrdiff_t offset, int count) const {
    const uint8_t* const* image = planes + static_cast<ptrdiff_t>(b) * channels;
    if (channels == 1) {
      Runs::convert(dst, image[0] + offset, scale, count);
      return;
    }
    ptrdiff_t pixel = offset / channels;
    int c = static_cast<int>(offset % channels);
    if (c == 0 && count % channels == 0) {
      // Whole pixels (every run but the ragged column ranges): a plane at a time.
      const int pixels = count / channels;
      for (int ch = 0; ch < channels; ++ch) {
        const uint8_t* plane = image[ch] + pixel;
        for (int p = 0; p < pixels; ++p)
          dst[p * channels + ch] = static_cast<float>(plane[p]) * scale;
      }
      return;
    }
    for (int i = 0; i < count; ++i) {
      dst[i] = static_cast<float>(image[c][pixel]) * scale;
      if (++c == channels) {
        c = 0;
        ++pixel;
      }
    }
  }
};

template <typename Runs, typename Source>
void im2col_source_loops(const Conv2dShape& s, const Source& source, int row_begin, int row_end,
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
    const int iy0 = oy * s.stride - s.pad;
    if (whole_rows && kx_lo == 0 && kx_hi == s.kernel_w && iy0 >= 0 && iy0 + s.kernel_h <= s.in_h) {
      // The whole patch inside the image (every row of an unpadded convolution), and the columns
      // whole kernel rows: one copy per kernel row.
      const ptrdiff_t at = (static_cast<ptrdiff_t>(iy0) * s.in_w + ix0) * s.in_c;
      const ptrdiff_t image_row = static_cast<ptrdiff_t>(s.in_w) * s.in_c;
      for (int ky = ky_begin; ky < ky_end; ++ky)
        source.copy(dst + (ky - ky_begin) * run, b, at + ky * image_row, run);
    } else {
      for (int ky = 0; ky < s.kernel_h; ++ky) {
        const int base = ky * run;
        const int iy = oy * s.stride - s.pad + ky;
        const bool empty = iy < 0 || iy >= s.in_h || kx_lo >= kx_hi;
        // The image element under kernel column kx_lo of this kernel row; -1: no image there.
        const ptrdiff_t at =
            empty ? -1 : (static_cast<ptrdiff_t>(iy) * s.in_w + ix0 + kx_lo) * s.in_c;
        if (all_columns) {
          float* d = dst + base;
          if (empty) {
            Runs::zero(d, run);
            continue;
          }
          Runs::zero(d, kx_lo * s.in_c);
          source.copy(d + kx_lo * s.in_c, b, at, (kx_hi - kx_lo) * s.in_c);
          Runs::zero(d + kx_hi * s.in_c, (s.kernel_w - kx_hi) * s.in_c);
          continue;
        }
        if (base >= col_end || base + run <= col_begin) continue;
        // Patch offsets [off, off + len) clipped to the requested columns, read from the image
        // element `from` on; from < 0 is zeros.
        auto put = [&](int off, int len, ptrdiff_t from) {
          const int lo = off > col_begin ? off : col_begin;
          const int hi = off + len < col_end ? off + len : col_end;
          if (lo >= hi) return;
          if (from < 0) {
            Runs::zero(dst + (lo - col_begin), hi - lo);
          } else {
            source.copy(dst + (lo - col_begin), b, from + (lo - off), hi - lo);
          }
        };
        if (empty) {
          put(base, run, -1);
          continue;
        }
        put(base, kx_lo * s.in_c, -1);
        put(base + kx_lo * s.in_c, (kx_hi - kx_lo) * s.in_c, at);
        put(base + kx_hi * s.in_c, (s.kernel_w - kx_hi) * s.in_c, -1);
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
void im2col_loops(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                  int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  const F32Source<Runs> source{input, static_cast<ptrdiff_t>(s.in_h) * s.in_w * s.in_c};
  im2col_source_loops<Runs>(s, source, row_begin, row_end, col_begin, col_end, out, ldo);
}

template <typename Runs>
void im2col_u8_loops(const Conv2dShape& s, const U8Planes& input, int row_begin, int row_end,
                     int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  const U8PlanesSource<Runs> source{input.planes, input.scale, s.in_c};
  im2col_source_loops<Runs>(s, source, row_begin, row_end, col_begin, col_end, out, ldo);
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
