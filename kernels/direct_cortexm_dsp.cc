// The int16-activation layers (kernels/direct_s16.h) on the ARMv7E-M DSP extension (Cortex-M4/M7,
// __ARM_FEATURE_DSP), CMSIS-NN style: SMLAD multiplies two pairs of int16 and adds both products
// to an int32 accumulator in one instruction, wrapping like the reference's sums.
//
// Convolutions: int8 weights need widening to int16 before SMLAD (SXTB16 takes bytes 0 and 2,
// or 1 and 3, so a natural-order pair also needs a PKHBT/PKHTB). Each weight of a convolution is
// used at every output pixel, so the weights of four output channels are widened once into scratch
// (4 x patch int16) and then every pixel reads them as ready pairs: a 4x1 tile (four channels, one
// pixel) per group of four k takes one LDRD of activations, four of weights and eight SMLAD, 16
// MACs in 13 instructions, with every accumulator in a register.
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

// SXTB16 of v rotated right by 8: bytes 1 and 3 (ACLE has no rotating form; GCC does not fold
// the rotation into the instruction by itself).
inline uint32_t sxtb16_ror8(uint32_t v) {
  uint32_t r;
  __asm__("sxtb16 %0, %1, ror #8" : "=r"(r) : "r"(v));
  return r;
}

// Bytes w0 w1 w2 w3 of v as the int16 pairs (w0, w1) and (w2, w3).
inline void widen4(uint32_t v, uint32_t* lo_pair, uint32_t* hi_pair) {
  const uint32_t even = static_cast<uint32_t>(__sxtb16(v));  // (w0, w2)
  const uint32_t odd = sxtb16_ror8(v);                       // (w1, w3)
  *lo_pair = (even & 0xFFFFu) | (odd << 16);                 // PKHBT
  *hi_pair = (odd & 0xFFFF0000u) | (even >> 16);             // PKHTB
}

inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  return __smlad(static_cast<int16x2_t>(a), static_cast<int16x2_t>(b), acc);
}

// Four channels' weights (rows c[0..3] of patch int8) as int16 in groups of four k:
// words [8g + 2j, 8g + 2j + 1] = channel j's pairs (w0, w1), (w2, w3) of group g.
void widen_channels(const int8_t* const* c, int patch, Word* out) {
  for (int p = 0; p < patch; p += 4, out += 8)
    for (int j = 0; j < 4; ++j)
      widen4(load_unaligned(c[j] + p), &out[2 * j], &out[2 * j + 1]);
}

// s16_epilogue's value with the bias already looked up (0 without one) and ReLU as VMAXNM:
// maxNum(v, +0) is v for v > 0 and +0 for -0, negatives and NaN, exactly !(v > 0) -> 0.
inline float dsp_epilogue(int32_t sum, float scale, float shift, bool relu) {
  const float v = static_cast<float>(sum) * scale + shift;
  return relu ? __builtin_fmaxf(v, 0.0f) : v;
}

struct Sums {
  int32_t s[4];
};

// The 4x1 tile (four channels, one pixel) over a pixel's whole patch: kh runs of `run` int16,
// run % 4 == 0. Per group of four k: one LDRD of activations, two LDM of four weight words, eight
// SMLAD; the loop's compare and branch come once per two groups where run % 8 == 0: 12
// instructions for 16 MACs. Written in assembly because GCC splits the weight loads into eight
// LDR and, at -Os, spills the accumulators.
#define RLS_DSP_GROUP                   \
  "ldrd  %[x0], %[x1], [%[x]], #8\n\t"  \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s0], r8, %[x0], %[s0]\n\t"   \
  "smlad %[s0], r9, %[x1], %[s0]\n\t"   \
  "smlad %[s1], r10, %[x0], %[s1]\n\t"  \
  "smlad %[s1], r11, %[x1], %[s1]\n\t"  \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s2], r8, %[x0], %[s2]\n\t"   \
  "smlad %[s2], r9, %[x1], %[s2]\n\t"   \
  "smlad %[s3], r10, %[x0], %[s3]\n\t"  \
  "smlad %[s3], r11, %[x1], %[s3]\n\t"
#define RLS_DSP_TILE_OPERANDS                                                             \
  : [s0] "+r"(s0), [s1] "+r"(s1), [s2] "+r"(s2), [s3] "+r"(s3), [x] "+r"(x), [w] "+r"(w), \
    [x0] "=&r"(x0), [x1] "=&r"(x1)

inline Sums tile_4x1(const int16_t* pixel, size_t row_stride, int kh, int run, const Word* w) {
  int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  uint32_t x0, x1;
  if (run == 8) {
    // A short run (conv1: 8 x 1 channel): the kernel rows loop in assembly too, two groups each.
    const Word* x = reinterpret_cast<const Word*>(pixel);
    const uint32_t step = static_cast<uint32_t>((row_stride - 8) * sizeof(int16_t));
    int rows = kh;
    __asm__ volatile("1:\n\t" RLS_DSP_GROUP RLS_DSP_GROUP
                     "ldr   %[x0], %[step]\n\t"
                     "add   %[x], %[x], %[x0]\n\t"
                     "subs  %[rows], %[rows], #1\n\t"
                     "bne   1b" RLS_DSP_TILE_OPERANDS,
                     [rows] "+r"(rows)
                     : [step] "m"(step)
                     : "r8", "r9", "r10", "r11", "cc", "memory");
    return Sums{{s0, s1, s2, s3}};
  }
  for (int ky = 0; ky < kh; ++ky) {
    const Word* x = reinterpret_cast<const Word*>(pixel + ky * row_stride);
    const Word* end = x + run / 2;
    if (run % 8 == 0) {
      __asm__ volatile("1:\n\t" RLS_DSP_GROUP RLS_DSP_GROUP
                       "cmp   %[x], %[end]\n\t"
                       "bne   1b" RLS_DSP_TILE_OPERANDS
                       : [end] "r"(end)
                       : "r8", "r9", "r10", "r11", "cc", "memory");
    } else {
      __asm__ volatile("1:\n\t" RLS_DSP_GROUP
                       "cmp   %[x], %[end]\n\t"
                       "bne   1b" RLS_DSP_TILE_OPERANDS
                       : [end] "r"(end)
                       : "r8", "r9", "r10", "r11", "cc", "memory");
    }
  }
  return Sums{{s0, s1, s2, s3}};
}

#undef RLS_DSP_GROUP
#undef RLS_DSP_TILE_OPERANDS

// Four dense rows over `groups` groups of four k. Rows 1 and 3 are addressed from rows 0 and 2
// plus the row length, so the loop fits the registers: per group one LDRD of the reordered input,
// then per row one LDR of four weights, two SXTB16 and two SMLAD; compare and branch: 23
// instructions for 16 MACs.
inline void rows_4(const Word* xp, int groups, const int8_t* w0, const int8_t* w2, int in,
                   int32_t* sums) {
  if (groups == 0) return;
  const Word* end = xp + 2 * groups;
  int32_t a = sums[0], b = sums[1], c = sums[2], d = sums[3];
  uint32_t xe, xo, v, t;
  __asm__ volatile(
      "1:\n\t"
      "ldrd   %[xe], %[xo], [%[xp]], #8\n\t"
      "ldr    %[v], [%[w0], %[in]]\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "smlad  %[b], %[t], %[xe], %[b]\n\t"
      "smlad  %[b], %[v], %[xo], %[b]\n\t"
      "ldr    %[v], [%[w0]], #4\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "smlad  %[a], %[t], %[xe], %[a]\n\t"
      "smlad  %[a], %[v], %[xo], %[a]\n\t"
      "ldr    %[v], [%[w2], %[in]]\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "smlad  %[d], %[t], %[xe], %[d]\n\t"
      "smlad  %[d], %[v], %[xo], %[d]\n\t"
      "ldr    %[v], [%[w2]], #4\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "smlad  %[c], %[t], %[xe], %[c]\n\t"
      "smlad  %[c], %[v], %[xo], %[c]\n\t"
      "cmp    %[xp], %[end]\n\t"
      "bne    1b"
      : [a] "+r"(a), [b] "+r"(b), [c] "+r"(c), [d] "+r"(d), [xp] "+r"(xp), [w0] "+r"(w0),
        [w2] "+r"(w2), [xe] "=&r"(xe), [xo] "=&r"(xo), [v] "=&r"(v), [t] "=&r"(t)
      : [end] "r"(end), [in] "r"(in)
      : "cc", "memory");
  sums[0] = a;
  sums[1] = b;
  sums[2] = c;
  sums[3] = d;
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
  if (run % 4 != 0 || !aligned || scratch_bytes < 8 * static_cast<size_t>(patch)) return false;
  Word* wide = static_cast<Word*>(scratch);
  const int out_h = s.out_h(), out_w = s.out_w();
  const int pixels = out_h * out_w;
  for (int oc = 0; oc < s.out_c; oc += 4) {
    // A ragged last group repeats its last channel; the copies' sums are not stored.
    int channel[4];
    const int8_t* rows[4];
    float scale[4], shift[4];
    for (int j = 0; j < 4; ++j) {
      channel[j] = oc + j < s.out_c ? oc + j : s.out_c - 1;
      rows[j] = weights + static_cast<size_t>(channel[j]) * patch;
      scale[j] = input_scale * w_scales[channel[j]];
      shift[j] = bias != nullptr ? bias[channel[j]] : 0.0f;
    }
    const int live = s.out_c - oc < 4 ? s.out_c - oc : 4;
    widen_channels(rows, patch, wide);
    for (int b = 0; b < s.batch; ++b) {
      const int16_t* image = input + static_cast<size_t>(b) * s.in_h * row_stride;
      float* out = output + static_cast<size_t>(b) * pixels * s.out_c + oc;
      int oy = 0, ox = 0;
      for (int p = 0; p < pixels; ++p, out += s.out_c) {
        const int16_t* corner = image + static_cast<size_t>(oy) * s.stride * row_stride +
                                static_cast<size_t>(ox) * s.stride * s.in_c;
        const Sums t = tile_4x1(corner, row_stride, s.kernel_h, run, wide);
        if (live == 4) {
          out[0] = dsp_epilogue(t.s[0], scale[0], shift[0], relu);
          out[1] = dsp_epilogue(t.s[1], scale[1], shift[1], relu);
          out[2] = dsp_epilogue(t.s[2], scale[2], shift[2], relu);
          out[3] = dsp_epilogue(t.s[3], scale[3], shift[3], relu);
        } else {
          for (int j = 0; j < live; ++j)
            out[j] = dsp_epilogue(t.s[j], scale[j], shift[j], relu);
        }
        if (++ox == out_w) {
          ox = 0;
          ++oy;
        }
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
    const int16_t* row_in = x + static_cast<size_t>(b) * in;
    // (x0, x2) and (x1, x3) per group of four, the pairs SXTB16 makes of four weight bytes.
    for (int g = 0; g < groups; ++g) {
      uint32_t x01, x23;
      std::memcpy(&x01, row_in + 4 * g, 4);
      std::memcpy(&x23, row_in + 4 * g + 2, 4);
      pairs[2 * g] = (x01 & 0xFFFFu) | (x23 << 16);
      pairs[2 * g + 1] = (x23 & 0xFFFF0000u) | (x01 >> 16);
    }
    for (int o = 0; o < out; o += 4) {
      // A ragged last block repeats its last row; the copies' sums are not stored.
      int row[4];
      for (int j = 0; j < 4; ++j)
        row[j] = o + j < out ? o + j : out - 1;
      int32_t sums[4] = {0, 0, 0, 0};
      const int8_t* w0 = weights + static_cast<size_t>(row[0]) * in;
      const int8_t* w2 = weights + static_cast<size_t>(row[2]) * in;
      if (row[1] == row[0] + 1 && row[3] == row[2] + 1) {
        rows_4(pairs, groups, w0, w2, in, sums);
      } else {
        for (int j = 0; j < 4; ++j) {  // ragged: rows one at a time, in C
          uint32_t t = 0;
          for (int p = 0; p < full; ++p)
            t += static_cast<uint32_t>(int32_t{row_in[p]} *
                                       int32_t{weights[static_cast<size_t>(row[j]) * in + p]});
          sums[j] = static_cast<int32_t>(t);
        }
      }
      float* yb = y + static_cast<size_t>(b) * out;
      const int live = out - o < 4 ? out - o : 4;
      for (int j = 0; j < live; ++j) {
        const int8_t* wr = weights + static_cast<size_t>(row[j]) * in;
        uint32_t t = static_cast<uint32_t>(sums[j]);
        for (int p = full; p < in; ++p)
          t += static_cast<uint32_t>(int32_t{row_in[p]} * int32_t{wr[p]});
        yb[o + j] =
            s16_epilogue(static_cast<int32_t>(t), x_scale * w_scales[o + j], bias, o + j, relu);
      }
    }
  }
  return true;
}

}  // namespace rls::kernels::internal
