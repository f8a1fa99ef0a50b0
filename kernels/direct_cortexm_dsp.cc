// The int16-activation layers (kernels/direct_s16.h) on the ARMv7E-M DSP extension (Cortex-M4/M7,
// __ARM_FEATURE_DSP), CMSIS-NN style: SMLAD multiplies two pairs of int16 and adds both products
// to an int32 accumulator in one instruction, wrapping like the reference's sums.
//
// Convolutions: int8 weights need widening to int16 before SMLAD (SXTB16 takes bytes 0 and 2,
// or 1 and 3, so a natural-order pair also needs a PKHBT/PKHTB). Each weight of a convolution is
// used at every output pixel, so the weights of two output channels are widened once into scratch
// (2 x patch int16) and then every pixel pair reads them as ready pairs: a 2x2 tile (two channels,
// two pixels) per group of four k takes two LDRD of weights, two of activations and eight SMLAD,
// 16 MACs in about 12 instructions.
// Dense layers: each weight is used once, so the input row is reordered instead (once per call, in
// scratch) into the pairs SXTB16 produces, (x0, x2) and (x1, x3); a group of four k of two rows is
// one LDRD of x, two LDR of weights, four SXTB16 and four SMLAD.
// Shapes outside what these loops assume (a kernel row's run of kw * in_c not a multiple of 4,
// activations not 4-byte aligned) return false and run the reference.
#include <arm_acle.h>

#include <cstring>

#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal {
namespace {

// Words read from int16 or int8 arrays: may_alias keeps the accesses legal, aligned(4) lets the
// compiler pair them into LDRD.
typedef uint32_t __attribute__((may_alias, aligned(4))) Word;

inline uint32_t load_unaligned(const int8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof(v));  // LDR: the M7 reads unaligned words from normal memory
  return v;
}

// Bytes w0 w1 w2 w3 of v as the int16 pairs (w0, w1) and (w2, w3).
inline void widen4(uint32_t v, uint32_t* lo_pair, uint32_t* hi_pair) {
  const uint32_t even = static_cast<uint32_t>(__sxtb16(v));                     // (w0, w2)
  const uint32_t odd = static_cast<uint32_t>(__sxtb16((v >> 8) | (v << 24)));  // (w1, w3)
  *lo_pair = (even & 0xFFFFu) | (odd << 16);                                    // PKHBT
  *hi_pair = (odd & 0xFFFF0000u) | (even >> 16);                                // PKHTB
}

inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  return __smlad(static_cast<int16x2_t>(a), static_cast<int16x2_t>(b), acc);
}

// Two channels' weights (rows a and b of patch int8) as int16 in groups of four k:
// words [4g, 4g+1] = a's pairs, [4g+2, 4g+3] = b's.
void widen_channel_pair(const int8_t* a, const int8_t* b, int patch, Word* out) {
  for (int p = 0; p < patch; p += 4, out += 4) {
    widen4(load_unaligned(a + p), &out[0], &out[1]);
    widen4(load_unaligned(b + p), &out[2], &out[3]);
  }
}

struct Tile {
  int32_t s[2][2] = {{0, 0}, {0, 0}};  // [channel][pixel]
};

// The 2x2 tile over one pixel pair's whole patch (kh runs of `run` int16, run % 4 == 0).
inline Tile tile_2x2(const int16_t* pa, const int16_t* pb, size_t row_stride, int kh, int run,
                     const Word* w) {
  int32_t a0 = 0, a1 = 0, b0 = 0, b1 = 0;  // channel a/b x pixel 0/1
  for (int ky = 0; ky < kh; ++ky) {
    const Word* xa = reinterpret_cast<const Word*>(pa + ky * row_stride);
    const Word* xb = reinterpret_cast<const Word*>(pb + ky * row_stride);
    const Word* end = xa + run / 2;
    for (; xa < end; xa += 2, xb += 2, w += 4) {
      const uint32_t x0 = xa[0], x1 = xa[1], y0 = xb[0], y1 = xb[1];
      const uint32_t wa0 = w[0], wa1 = w[1];
      a0 = smlad(wa0, x0, a0);
      a0 = smlad(wa1, x1, a0);
      a1 = smlad(wa0, y0, a1);
      a1 = smlad(wa1, y1, a1);
      const uint32_t wb0 = w[2], wb1 = w[3];
      b0 = smlad(wb0, x0, b0);
      b0 = smlad(wb1, x1, b0);
      b1 = smlad(wb0, y0, b1);
      b1 = smlad(wb1, y1, b1);
    }
  }
  Tile t;
  t.s[0][0] = a0;
  t.s[0][1] = a1;
  t.s[1][0] = b0;
  t.s[1][1] = b1;
  return t;
}

}  // namespace

bool s16_conv2d_cortexm_dsp(const Conv2dShape& s, const int16_t* input, float input_scale,
                            const int8_t* weights, const float* w_scales, const float* bias,
                            bool relu, float* output, void* scratch, size_t scratch_bytes) {
  const int run = s.kernel_w * s.in_c;
  const int patch = s.patch();
  const size_t row_stride = static_cast<size_t>(s.in_w) * s.in_c;
  // Every run starts on a word: the base, the pixel step and the row step are even in int16.
  const bool aligned = reinterpret_cast<uintptr_t>(input) % 4 == 0 &&
                       (s.stride * s.in_c) % 2 == 0 && row_stride % 2 == 0 &&
                       (static_cast<size_t>(s.in_h) * row_stride) % 2 == 0;
  if (run % 4 != 0 || !aligned || scratch_bytes < 4 * static_cast<size_t>(patch)) return false;
  Word* wide = static_cast<Word*>(scratch);
  const int out_h = s.out_h(), out_w = s.out_w();
  const int pixels = out_h * out_w;
  for (int oc = 0; oc < s.out_c; oc += 2) {
    // An odd last channel is paired with itself; its second copy's sums are not stored.
    const int oc_b = oc + 1 < s.out_c ? oc + 1 : oc;
    widen_channel_pair(weights + static_cast<size_t>(oc) * patch,
                       weights + static_cast<size_t>(oc_b) * patch, patch, wide);
    const float scale_a = input_scale * w_scales[oc];
    const float scale_b = input_scale * w_scales[oc_b];
    for (int b = 0; b < s.batch; ++b) {
      const int16_t* image = input + static_cast<size_t>(b) * s.in_h * row_stride;
      float* out_image = output + static_cast<size_t>(b) * pixels * s.out_c;
      for (int p = 0; p < pixels; p += 2) {
        // An odd last pixel is paired with itself likewise.
        const int q = p + 1 < pixels ? p + 1 : p;
        const int16_t* pa = image + static_cast<size_t>(p / out_w) * s.stride * row_stride +
                            static_cast<size_t>(p % out_w) * s.stride * s.in_c;
        const int16_t* pb = image + static_cast<size_t>(q / out_w) * s.stride * row_stride +
                            static_cast<size_t>(q % out_w) * s.stride * s.in_c;
        const Tile t = tile_2x2(pa, pb, row_stride, s.kernel_h, run, wide);
        float* out_p = out_image + static_cast<size_t>(p) * s.out_c;
        float* out_q = out_image + static_cast<size_t>(q) * s.out_c;
        out_p[oc] = s16_epilogue(t.s[0][0], scale_a, bias, oc, relu);
        out_q[oc] = s16_epilogue(t.s[0][1], scale_a, bias, oc, relu);
        out_p[oc_b] = s16_epilogue(t.s[1][0], scale_b, bias, oc_b, relu);
        out_q[oc_b] = s16_epilogue(t.s[1][1], scale_b, bias, oc_b, relu);
      }
    }
  }
  return true;
}

bool s16_dense_cortexm_dsp(int batch, int in, int out, const int16_t* x, float x_scale,
                           const int8_t* weights, const float* w_scales, const float* bias,
                           bool relu, float* y, void* scratch, size_t scratch_bytes) {
  const int groups = in / 4;
  const int full = groups * 4;
  if (scratch_bytes < 2 * static_cast<size_t>(full)) return false;
  Word* pairs = static_cast<Word*>(scratch);
  for (int b = 0; b < batch; ++b) {
    const int16_t* row = x + static_cast<size_t>(b) * in;
    // (x0, x2) and (x1, x3) per group of four, the pairs SXTB16 makes of four weight bytes.
    for (int g = 0; g < groups; ++g) {
      uint32_t x01, x23;
      std::memcpy(&x01, row + 4 * g, 4);
      std::memcpy(&x23, row + 4 * g + 2, 4);
      pairs[2 * g] = (x01 & 0xFFFFu) | (x23 << 16);
      pairs[2 * g + 1] = (x23 & 0xFFFF0000u) | (x01 >> 16);
    }
    for (int o = 0; o < out; o += 2) {
      const int o2 = o + 1 < out ? o + 1 : o;
      const int8_t* w0 = weights + static_cast<size_t>(o) * in;
      const int8_t* w1 = weights + static_cast<size_t>(o2) * in;
      int32_t s0 = 0, s1 = 0;
      const Word* xp = pairs;
      for (int p = 0; p < full; p += 4, xp += 2) {
        const uint32_t xe = xp[0], xo = xp[1];
        const uint32_t v0 = load_unaligned(w0 + p), v1 = load_unaligned(w1 + p);
        s0 = smlad(static_cast<uint32_t>(__sxtb16(v0)), xe, s0);
        s0 = smlad(static_cast<uint32_t>(__sxtb16((v0 >> 8) | (v0 << 24))), xo, s0);
        s1 = smlad(static_cast<uint32_t>(__sxtb16(v1)), xe, s1);
        s1 = smlad(static_cast<uint32_t>(__sxtb16((v1 >> 8) | (v1 << 24))), xo, s1);
      }
      uint32_t t0 = static_cast<uint32_t>(s0), t1 = static_cast<uint32_t>(s1);
      for (int p = full; p < in; ++p) {
        t0 += static_cast<uint32_t>(int32_t{row[p]} * int32_t{w0[p]});
        t1 += static_cast<uint32_t>(int32_t{row[p]} * int32_t{w1[p]});
      }
      float* yb = y + static_cast<size_t>(b) * out;
      yb[o] = s16_epilogue(static_cast<int32_t>(t0), x_scale * w_scales[o], bias, o, relu);
      yb[o2] = s16_epilogue(static_cast<int32_t>(t1), x_scale * w_scales[o2], bias, o2, relu);
    }
  }
  return true;
}

}  // namespace rls::kernels::internal
