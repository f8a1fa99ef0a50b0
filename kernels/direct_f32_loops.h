// The f32 direct layers (kernels/direct.h) written once over a vector type V (simd_avx2.h,
// simd_avx512.h, simd_neon.h) and instantiated by each ISA's file (direct_f32_avx2.cc, ...), as
// gemm_blocked.h and im2col_loops.h are: the anonymous namespace keeps every instantiation
// private to the object compiled with that ISA's flags.
//
// Why this loop order: the weights are read in place from a mapped file (no repacking, no
// scratch), and with NHWC input and [out_c][kh][kw][in_c] weights the part of a patch under one
// kernel row is a contiguous run of kw * in_c values in both. So vectors run along that run (the
// dense layer's k), and one pass computes a tile of a few output channels at a few output pixels:
// each weight vector is loaded once for every pixel of the tile and each input vector (for u8
// bytes: widened) once for every channel, and the tile's accumulators are the independent chains
// that cover the FMA latency. A run's last partial vector is loaded zero-filled, so no shape needs
// scalar code. Lanes are added once per output, then the scalar path's epilogue expression.
// Only the files of kernels/ include it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {
namespace {

// A convolution's tile: 4 output channels at 3 output pixels, 12 accumulators, each weight vector
// loaded once for 3 FMAs and each input vector once for 4. On Zen 3 it measured faster on conv2
// and conv3 than 8 channels at one pixel, and 2 or 4 pixels slower (GCC then reloads the weights
// as FMA memory operands, or spills AVX2's 16 registers).
constexpr int kRows = 4;
constexpr int kPixels = 3;
// A dense layer's rows per pass: each weight is used once, so 8 rows of FMA chains just cover the
// latency while the weights stream in (fc1: 6.4 MB, from L3 at best).
constexpr int kDenseRows = 8;

template <typename V>
inline typename V::Reg load_input(const float* p) {
  return V::load(p);
}
template <typename V>
inline typename V::Reg load_input(const uint8_t* p) {
  return V::from_u8(p);
}
template <typename V>
inline typename V::Reg load_input_partial(const float* p, int n) {
  return V::load_partial(p, n);
}
template <typename V>
inline typename V::Reg load_input_partial(const uint8_t* p, int n) {
  return V::from_u8_partial(p, n);
}

// sums[i * R + r] = sum_{ky < kh} sum_{p < run} w[r * w_stride + ky * run + p] *
// x[i][ky * x_stride + p] for i < P, r < R: R weight rows against P inputs of kh runs each (kh = 1
// and x_stride = 0 for a dense layer).
template <typename V, int P, int R, typename In>
void dot_tile(const In* const* x, size_t x_stride, int kh, int run, const float* w, size_t w_stride,
              float* sums) {
  using Reg = typename V::Reg;
  constexpr int L = V::kLanes;
  const int full = run / L * L;
  const int tail = run - full;
  Reg acc[P][R];
  for (int i = 0; i < P; ++i)
    for (int r = 0; r < R; ++r)
      acc[i][r] = V::zero();
  for (int ky = 0; ky < kh; ++ky) {
    const size_t xo = ky * x_stride;
    const float* wr = w + static_cast<size_t>(ky) * run;
    for (int p = 0; p < full; p += L) {
      Reg xv[P];
      for (int i = 0; i < P; ++i)
        xv[i] = load_input<V>(x[i] + xo + p);
      for (int r = 0; r < R; ++r) {
        const Reg wv = V::load(wr + r * w_stride + p);
        for (int i = 0; i < P; ++i)
          acc[i][r] = V::fma(wv, xv[i], acc[i][r]);
      }
    }
    if (tail > 0) {
      Reg xv[P];
      for (int i = 0; i < P; ++i)
        xv[i] = load_input_partial<V>(x[i] + xo + full, tail);
      for (int r = 0; r < R; ++r) {
        const Reg wv = V::load_partial(wr + r * w_stride + full, tail);
        for (int i = 0; i < P; ++i)
          acc[i][r] = V::fma(wv, xv[i], acc[i][r]);
      }
    }
  }
  for (int i = 0; i < P; ++i)
    for (int r = 0; r < R; ++r)
      sums[i * R + r] = V::reduce_add(acc[i][r]);
}

template <typename V, int R, typename In>
void dot_rows(const In* x, size_t x_stride, int kh, int run, const float* w, size_t w_stride,
              float* sums) {
  dot_tile<V, 1, R>(&x, x_stride, kh, run, w, w_stride, sums);
}

// out[r] = relu?(sums[r] * scale + bias[r]) for r < rows: the scalar path's epilogue.
inline void finish(int rows, const float* sums, float scale, const float* bias, bool relu,
                   float* out) {
  for (int r = 0; r < rows; ++r) {
    float v = sums[r] * scale + (bias != nullptr ? bias[r] : 0.0f);
    if (relu && !(v > 0)) v = 0;
    out[r] = v;
  }
}

// One row x of a dense layer against all `rows` weight rows: kDenseRows at a time, then 4, then
// one by one.
template <typename V>
void dense_row(int rows, int k, const float* x, const float* w, const float* bias, bool relu,
               float* out) {
  float sums[kDenseRows];
  int r = 0;
  for (; r + kDenseRows <= rows; r += kDenseRows) {
    dot_rows<V, kDenseRows>(x, 0, 1, k, w + static_cast<size_t>(r) * k, k, sums);
    finish(kDenseRows, sums, 1.0f, bias != nullptr ? bias + r : nullptr, relu, out + r);
  }
  if (r + 4 <= rows) {
    dot_rows<V, 4>(x, 0, 1, k, w + static_cast<size_t>(r) * k, k, sums);
    finish(4, sums, 1.0f, bias != nullptr ? bias + r : nullptr, relu, out + r);
    r += 4;
  }
  for (; r < rows; ++r) {
    dot_rows<V, 1>(x, 0, 1, k, w + static_cast<size_t>(r) * k, k, sums);
    finish(1, sums, 1.0f, bias != nullptr ? bias + r : nullptr, relu, out + r);
  }
}

// Output channels [oc, oc + R) at every output pixel of one image: the channels' weights (R
// patches: 16 KB for conv2, 18 KB for conv3) stay in L1 while the pixels go by, where the other
// loop order would read every weight of the layer from L2 at each pixel.
template <typename V, int R, typename In>
void conv_channels(const Conv2dShape& s, int oc, const In* image, float input_scale,
                   const float* weights, const float* bias, bool relu, float* out_image) {
  const int out_h = s.out_h();
  const int out_w = s.out_w();
  const int run = s.kernel_w * s.in_c;
  const size_t row_stride = static_cast<size_t>(s.in_w) * s.in_c;
  const size_t k = static_cast<size_t>(s.kernel_h) * run;
  const float* w = weights + oc * k;
  const float* b = bias != nullptr ? bias + oc : nullptr;
  const int pixels = out_h * out_w;
  float sums[kPixels * R];
  const In* x[kPixels];
  int px = 0;
  for (; px + kPixels <= pixels; px += kPixels) {
    for (int i = 0; i < kPixels; ++i) {
      const int oy = (px + i) / out_w, ox = (px + i) % out_w;
      x[i] = image + static_cast<size_t>(oy) * s.stride * row_stride +
             static_cast<size_t>(ox) * s.stride * s.in_c;
    }
    dot_tile<V, kPixels, R>(x, row_stride, s.kernel_h, run, w, k, sums);
    for (int i = 0; i < kPixels; ++i)
      finish(R, sums + i * R, input_scale, b, relu,
             out_image + static_cast<size_t>(px + i) * s.out_c + oc);
  }
  for (; px < pixels; ++px) {
    const int oy = px / out_w, ox = px % out_w;
    x[0] = image + static_cast<size_t>(oy) * s.stride * row_stride +
           static_cast<size_t>(ox) * s.stride * s.in_c;
    dot_tile<V, 1, R>(x, row_stride, s.kernel_h, run, w, k, sums);
    finish(R, sums, input_scale, b, relu, out_image + static_cast<size_t>(px) * s.out_c + oc);
  }
}

template <typename V, typename In>
void conv_direct(const Conv2dShape& s, const In* input, float input_scale, const float* weights,
                 const float* bias, bool relu, float* output) {
  const size_t in_image = static_cast<size_t>(s.in_h) * s.in_w * s.in_c;
  const size_t out_image = static_cast<size_t>(s.out_h()) * s.out_w() * s.out_c;
  for (int b = 0; b < s.batch; ++b) {
    const In* image = input + b * in_image;
    float* out = output + b * out_image;
    int oc = 0;
    for (; oc + kRows <= s.out_c; oc += kRows)
      conv_channels<V, kRows>(s, oc, image, input_scale, weights, bias, relu, out);
    for (; oc < s.out_c; ++oc)
      conv_channels<V, 1>(s, oc, image, input_scale, weights, bias, relu, out);
  }
}

template <typename V>
void dense_direct(int batch, int in, int out, const float* x, const float* weights,
                  const float* bias, bool relu, float* y) {
  for (int b = 0; b < batch; ++b)
    dense_row<V>(out, in, x + static_cast<size_t>(b) * in, weights, bias, relu,
                 y + static_cast<size_t>(b) * out);
}

}  // namespace
}  // namespace rls::kernels::internal
