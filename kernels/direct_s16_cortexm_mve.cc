// The int16-activation layers (kernels/direct_s16.h) on Helium (MVE: Cortex-M55/M85,
// __ARM_FEATURE_MVE), in the manner of CMSIS-NN's MVE s16 kernels: VLDRB.S16 loads eight int8
// weights already sign-extended to int16, so weights are read straight from flash with no
// widening pass, and VMLADAVA.S16 adds the eight int16 x int16 products of two vectors to a scalar
// int32 accumulator in one instruction, wrapping modulo 2^32 as the reference's uint32 sums do:
// every path gives the same bits.
//
// What limits both layers is loads, not multiplies: each VMLADAVA needs a vector of activations and
// one of weights, so a tile reuses each load across several accumulators. VMLADAVA accumulates into
// an even-numbered core register (r0, r2, ..., r12: seven of them, lr being the loop counter of
// the low-overhead loop) and a widening VLDRB takes its base in a low one (r0-r7), which caps a
// tile at five to seven sums.
// Convolutions: two output channels by three output pixels (six sums), per group of eight k three
// activation and two weight loads for six VMLADAVA: 48 MACs in 12 instructions with the loop end.
// The three pixels' patches are first gathered into scratch, interleaved by groups of eight, so
// the tile's loop runs over the whole patch with one activation pointer (no kernel-row loop, whose
// pointer steps GCC spills) and then serves every channel pair. Channels in pairs because the DQN's
// channel counts are even; a pixel left over after the threes is a dense layer over its patch.
// The tiles store raw sums and one vector pass per layer applies the scales, bias and ReLU.
// Dense layers: every weight is used once, so only the input vector is shared, by five rows:
// 40 MACs in 12 instructions.
// The hot loops are inline assembly: GCC 12 spills the pointers of the intrinsic versions inside
// the loop. A patch or input length that is not a multiple of 8 ends in one predicated group
// (VCTP, zeroing weight loads), and a patch too small for the scratch the dispatcher sizes (at
// most 4) runs the same tile by kernel rows: no shape falls back to the reference.
#include <arm_mve.h>

#include "kernels/cortexm_mve_internal.h"
#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal {
namespace {

// The convolution tiles store raw int32 sums in the output array, which the epilogue pass turns
// into floats in place: may_alias keeps the two views of one memory legal.
typedef int32_t __attribute__((may_alias)) RawSum;

// One pixel's patch (kh runs of `run` int16 from `corner`, row_stride apart) into lanes 0..7 of
// every group of 24 int16 at xs; the lanes of the last group past the patch are zeroed.
void gather(const int16_t* corner, size_t row_stride, int kh, int run, int16_t* xs) {
  if (run == 8) {  // conv1's single-channel rows: one vector a row
    for (int ky = 0; ky < kh; ++ky, corner += row_stride, xs += 24)
      vstrhq_s16(xs, vldrhq_s16(corner));
    return;
  }
  if (run % 8 == 0) {
    int16_t* dst = xs;
    for (int ky = 0; ky < kh; ++ky) {
      const int16_t* src = corner + ky * row_stride;
      for (int g = 0; g < run / 8; ++g, src += 8, dst += 24)
        vstrhq_s16(dst, vldrhq_s16(src));
    }
    return;
  }
  int e = 0;
  for (int ky = 0; ky < kh; ++ky)
    for (int i = 0; i < run; ++i, ++e)
      xs[(e / 8) * 24 + e % 8] = corner[ky * row_stride + i];
  for (; e % 8 != 0; ++e)
    xs[(e / 8) * 24 + e % 8] = 0;
}

// Channels w0, w1 (patch int8 each) at the three pixels gathered at xs: s[c * 3 + j].
inline void tile_gathered(const int16_t* xs, int groups, int tail, const int8_t* w0,
                          const int8_t* w1, int32_t* s) {
  int32_t a0 = 0, a1 = 0, a2 = 0, b0 = 0, b1 = 0, b2 = 0;
  if (groups > 0) {
    __asm__ volatile(
        "dls          lr, %[n]\n"
        "1:\n\t"
        "vldrb.s16    q3, [%[w0]], #8\n\t"
        "vldrh.16     q0, [%[x]], #48\n\t"
        "vldrh.16     q1, [%[x], #-32]\n\t"
        "vldrh.16     q2, [%[x], #-16]\n\t"
        "vmladava.s16 %[a0], q0, q3\n\t"
        "vmladava.s16 %[a1], q1, q3\n\t"
        "vmladava.s16 %[a2], q2, q3\n\t"
        "vldrb.s16    q3, [%[w1]], #8\n\t"
        "vmladava.s16 %[b0], q0, q3\n\t"
        "vmladava.s16 %[b1], q1, q3\n\t"
        "vmladava.s16 %[b2], q2, q3\n\t"
        "le           lr, 1b"
        : [a0] "+Te"(a0), [a1] "+Te"(a1), [a2] "+Te"(a2), [b0] "+Te"(b0), [b1] "+Te"(b1),
          [b2] "+Te"(b2), [x] "+r"(xs), [w0] "+l"(w0), [w1] "+l"(w1)
        : [n] "r"(groups)
        : "lr", "q0", "q1", "q2", "q3", "memory");
  }
  if (tail != 0) {
    // The weights' zeroing loads read nothing past the row and make the padding lanes add 0.
    const mve_pred16_t last = vctp16q(static_cast<uint32_t>(tail));
    const int16x8_t v0 = vldrhq_s16(xs);
    const int16x8_t v1 = vldrhq_s16(xs + 8);
    const int16x8_t v2 = vldrhq_s16(xs + 16);
    const int16x8_t c0 = vldrbq_z_s16(w0, last);
    const int16x8_t c1 = vldrbq_z_s16(w1, last);
    a0 = vmladavaq_s16(a0, v0, c0);
    a1 = vmladavaq_s16(a1, v1, c0);
    a2 = vmladavaq_s16(a2, v2, c0);
    b0 = vmladavaq_s16(b0, v0, c1);
    b1 = vmladavaq_s16(b1, v1, c1);
    b2 = vmladavaq_s16(b2, v2, c1);
  }
  s[0] = a0;
  s[1] = a1;
  s[2] = a2;
  s[3] = b0;
  s[4] = b1;
  s[5] = b2;
}

// The common case of the above in one piece of assembly: every channel pair of a layer (out_c
// even, patch a multiple of 8) at the three gathered pixels, the sums stored straight into the
// output rows of those pixels (o, o + c4 bytes, o + 2 * c4). Per pair that leaves 16 instructions
// around the loop instead of GCC's 35: the first group sets the sums instead of adding (no zeroing)
// and rows oc and oc + 1 are adjacent, so the next pair's weights follow on from w1.
void pairs_gathered(const int16_t* xs, int groups, const int8_t* weights, int patch, int pairs,
                    RawSum* o, size_t c4) {
  const int more = groups - 1;
  const int8_t* w0 = weights;
  const int8_t* w1 = weights + patch;
  const int16_t* x;
  int32_t a0, a1, a2, b0, b1, b2;
  __asm__ volatile(
      "2:\n\t"
      "ldr          %[x], %[xs]\n\t"
      "vldrb.s16    q3, [%[w0]], #8\n\t"
      "vldrh.16     q0, [%[x]], #48\n\t"
      "vldrh.16     q1, [%[x], #-32]\n\t"
      "vldrh.16     q2, [%[x], #-16]\n\t"
      "vmladav.s16  %[a0], q0, q3\n\t"
      "vmladav.s16  %[a1], q1, q3\n\t"
      "vmladav.s16  %[a2], q2, q3\n\t"
      "vldrb.s16    q3, [%[w1]], #8\n\t"
      "vmladav.s16  %[b0], q0, q3\n\t"
      "vmladav.s16  %[b1], q1, q3\n\t"
      "vmladav.s16  %[b2], q2, q3\n\t"
      "ldr          lr, %[more]\n\t"
      "wls          lr, lr, 3f\n"
      "1:\n\t"
      "vldrb.s16    q3, [%[w0]], #8\n\t"
      "vldrh.16     q0, [%[x]], #48\n\t"
      "vldrh.16     q1, [%[x], #-32]\n\t"
      "vldrh.16     q2, [%[x], #-16]\n\t"
      "vmladava.s16 %[a0], q0, q3\n\t"
      "vmladava.s16 %[a1], q1, q3\n\t"
      "vmladava.s16 %[a2], q2, q3\n\t"
      "vldrb.s16    q3, [%[w1]], #8\n\t"
      "vmladava.s16 %[b0], q0, q3\n\t"
      "vmladava.s16 %[b1], q1, q3\n\t"
      "vmladava.s16 %[b2], q2, q3\n\t"
      "le           lr, 1b\n"
      "3:\n\t"
      "strd         %[a0], %[b0], [%[o]]\n\t"
      "add          %[o], %[o], %[c4]\n\t"
      "strd         %[a1], %[b1], [%[o]]\n\t"
      "add          %[o], %[o], %[c4]\n\t"
      "strd         %[a2], %[b2], [%[o]]\n\t"
      "sub          %[o], %[o], %[c4], lsl #1\n\t"
      "add          %[o], %[o], #8\n\t"
      "ldr          %[x], %[patch]\n\t"
      "mov          %[w0], %[w1]\n\t"
      "add          %[w1], %[w1], %[x]\n\t"
      "subs         %[n], %[n], #1\n\t"
      "bne          2b"
      : [a0] "=&Te"(a0), [a1] "=&Te"(a1), [a2] "=&Te"(a2), [b0] "=&Te"(b0), [b1] "=&Te"(b1),
        [b2] "=&Te"(b2), [x] "=&r"(x), [w0] "+l"(w0), [w1] "+l"(w1), [o] "+r"(o), [n] "+r"(pairs)
      : [c4] "r"(c4), [xs] "m"(xs), [more] "m"(more), [patch] "m"(patch)
      : "lr", "q0", "q1", "q2", "q3", "cc", "memory");
}

// The same tile read from the image by kernel rows (patches too small for the scratch to hold
// three): the run's last group predicated when run % 8 != 0.
inline void tile_by_rows(const int16_t* const* corner, size_t row_stride, int kh, int run,
                         const int8_t* w0, const int8_t* w1, int32_t* s) {
  int32_t a0 = 0, a1 = 0, a2 = 0, b0 = 0, b1 = 0, b2 = 0;
  const mve_pred16_t all = vctp16q(8);
  for (int ky = 0; ky < kh; ++ky) {
    const int16_t* x0 = corner[0] + ky * row_stride;
    const int16_t* x1 = corner[1] + ky * row_stride;
    const int16_t* x2 = corner[2] + ky * row_stride;
    for (int i = 0; i < run; i += 8) {
      const mve_pred16_t p = run - i >= 8 ? all : vctp16q(static_cast<uint32_t>(run - i));
      const int16x8_t v0 = vldrhq_z_s16(x0 + i, p);
      const int16x8_t v1 = vldrhq_z_s16(x1 + i, p);
      const int16x8_t v2 = vldrhq_z_s16(x2 + i, p);
      const int16x8_t c0 = vldrbq_z_s16(w0 + i, p);
      const int16x8_t c1 = vldrbq_z_s16(w1 + i, p);
      a0 = vmladavaq_s16(a0, v0, c0);
      a1 = vmladavaq_s16(a1, v1, c0);
      a2 = vmladavaq_s16(a2, v2, c0);
      b0 = vmladavaq_s16(b0, v0, c1);
      b1 = vmladavaq_s16(b1, v1, c1);
      b2 = vmladavaq_s16(b2, v2, c1);
    }
    w0 += run;
    w1 += run;
  }
  s[0] = a0;
  s[1] = a1;
  s[2] = a2;
  s[3] = b0;
  s[4] = b1;
  s[5] = b2;
}

// s16_epilogue over a layer's raw sums in place ([pixel][out_c]), four channels a vector:
// float(sum) * (input_scale * w_scale) + bias (+0 without one, as the reference adds), then ReLU
// as VMAXNM with +0, which is !(v > 0) -> +0 for -0, negatives and NaN alike.
void finish(int pixels, int out_c, float input_scale, const float* w_scales, const float* bias,
            bool relu, float* output) {
  const float32x4_t zero = vdupq_n_f32(0.0f);
  if (out_c % 4 == 0) {
    // By blocks of four channels, down the pixels: the block's scales and bias are loaded once
    // and nothing is predicated (8 instructions for four outputs).
    for (int c = 0; c < out_c; c += 4) {
      const float32x4_t scale = vmulq_n_f32(vldrwq_f32(w_scales + c), input_scale);
      const float32x4_t shift = bias != nullptr ? vldrwq_f32(bias + c) : zero;
      float* o = output + c;
      if (relu) {
        for (int p = 0; p < pixels; ++p, o += out_c) {
          const float32x4_t v = vcvtq_f32_s32(vldrwq_s32(reinterpret_cast<const RawSum*>(o)));
          vstrwq_f32(o, vmaxnmq_f32(vaddq_f32(vmulq_f32(v, scale), shift), zero));
        }
      } else {
        for (int p = 0; p < pixels; ++p, o += out_c) {
          const float32x4_t v = vcvtq_f32_s32(vldrwq_s32(reinterpret_cast<const RawSum*>(o)));
          vstrwq_f32(o, vaddq_f32(vmulq_f32(v, scale), shift));
        }
      }
    }
    return;
  }
  for (int p = 0; p < pixels; ++p) {
    float* o = output + static_cast<size_t>(p) * out_c;
    for (int c = 0; c < out_c; c += 4) {
      const mve_pred16_t live = vctp32q(static_cast<uint32_t>(out_c - c));
      const int32x4_t sum = vldrwq_z_s32(reinterpret_cast<const RawSum*>(o + c), live);
      const float32x4_t scale = vmulq_n_f32(vldrwq_z_f32(w_scales + c, live), input_scale);
      float32x4_t v = vmulq_f32(vcvtq_f32_s32(sum), scale);
      v = vaddq_f32(v, bias != nullptr ? vldrwq_z_f32(bias + c, live) : zero);
      if (relu) v = vmaxnmq_f32(v, zero);
      vstrwq_p_f32(o + c, v, live);
    }
  }
}

// Five rows of `in` int8 against x (w[0..4]): s[0..4]. Five, not four: the sums take five of the
// even registers and the widening loads' pointers five of the eight low ones, the most both
// classes allow beside the loop counter; 40 MACs in 12 instructions.
// GCC's allocator does not find that assignment by itself ("impossible constraints"), so the
// registers are named (sums in r0, r2, r8, r10, r12, weight pointers in r1, r3, r4, r5, r6), the
// loop count comes from memory, and the function is not inlined, so that no caller's values
// compete for the two registers left.
__attribute__((noinline)) void rows_5(const int16_t* x, int in, const int8_t* const* w,
                                      int32_t* s) {
  register int32_t a0 __asm__("r0") = 0;
  register int32_t a1 __asm__("r2") = 0;
  register int32_t a2 __asm__("r8") = 0;
  register int32_t a3 __asm__("r10") = 0;
  register int32_t a4 __asm__("r12") = 0;
  register const int8_t* w0 __asm__("r1") = w[0];
  register const int8_t* w1 __asm__("r3") = w[1];
  register const int8_t* w2 __asm__("r4") = w[2];
  register const int8_t* w3 __asm__("r5") = w[3];
  register const int8_t* w4 __asm__("r6") = w[4];
  const int groups = in / 8;
  if (groups > 0) {
    __asm__ volatile(
        "ldr          lr, %[n]\n\t"
        "dls          lr, lr\n"
        "1:\n\t"
        "vldrh.16     q0, [%[x]], #16\n\t"
        "vldrb.s16    q1, [%[w0]], #8\n\t"
        "vldrb.s16    q2, [%[w1]], #8\n\t"
        "vmladava.s16 %[a0], q0, q1\n\t"
        "vldrb.s16    q1, [%[w2]], #8\n\t"
        "vmladava.s16 %[a1], q0, q2\n\t"
        "vldrb.s16    q2, [%[w3]], #8\n\t"
        "vmladava.s16 %[a2], q0, q1\n\t"
        "vldrb.s16    q1, [%[w4]], #8\n\t"
        "vmladava.s16 %[a3], q0, q2\n\t"
        "vmladava.s16 %[a4], q0, q1\n\t"
        "le           lr, 1b"
        : [a0] "+Te"(a0), [a1] "+Te"(a1), [a2] "+Te"(a2), [a3] "+Te"(a3), [a4] "+Te"(a4),
          [x] "+r"(x), [w0] "+l"(w0), [w1] "+l"(w1), [w2] "+l"(w2), [w3] "+l"(w3), [w4] "+l"(w4)
        : [n] "m"(groups)
        : "lr", "q0", "q1", "q2", "memory");
  }
  const int tail = in % 8;
  if (tail != 0) {
    const mve_pred16_t last = vctp16q(static_cast<uint32_t>(tail));
    const int16x8_t v = vldrhq_z_s16(x, last);
    a0 = vmladavaq_s16(a0, v, vldrbq_z_s16(w0, last));
    a1 = vmladavaq_s16(a1, v, vldrbq_z_s16(w1, last));
    a2 = vmladavaq_s16(a2, v, vldrbq_z_s16(w2, last));
    a3 = vmladavaq_s16(a3, v, vldrbq_z_s16(w3, last));
    a4 = vmladavaq_s16(a4, v, vldrbq_z_s16(w4, last));
  }
  s[0] = a0;
  s[1] = a1;
  s[2] = a2;
  s[3] = a3;
  s[4] = a4;
}

// sums[r] for the `out` rows of `in` int8 at weights, five at a time; a short last block repeats
// its last row and the copies are not stored.
template <typename Sum>
void all_rows(const int16_t* x, int in, const int8_t* weights, int out, Sum* sums) {
  for (int o = 0; o < out; o += 5) {
    const int8_t* w[5];
    for (int j = 0; j < 5; ++j)
      w[j] = weights + static_cast<size_t>(o + j < out ? o + j : out - 1) * in;
    int32_t t[5];
    rows_5(x, in, w, t);
    const int live = out - o < 5 ? out - o : 5;
    for (int j = 0; j < live; ++j)
      sums[o + j] = t[j];
  }
}

}  // namespace

bool s16_conv2d_cortexm_mve(const Conv2dShape& s, const int16_t* input, float input_scale,
                            const int8_t* weights, const float* w_scales, const float* bias,
                            bool relu, float* output, void* scratch, size_t scratch_bytes) {
  const int run = s.kernel_w * s.in_c;
  const int patch = s.patch();
  const int groups = patch / 8, tail = patch % 8;
  const size_t row_stride = static_cast<size_t>(s.in_w) * s.in_c;
  const int out_w = s.out_w();
  const int pixels = s.out_h() * out_w;
  // Three gathered patches: (groups + 1 if ragged) x 24 int16. The dispatcher's scratch
  // (s16_conv2d_direct_scratch_bytes, 8 B per k rounded to 4) holds them from patch 5 up.
  const size_t gathered = static_cast<size_t>(groups + (tail != 0 ? 1 : 0)) * 24 * sizeof(int16_t);
  const bool gathers = gathered <= scratch_bytes;
  int16_t* xs = static_cast<int16_t*>(scratch);
  for (int b = 0; b < s.batch; ++b) {
    const int16_t* image = input + static_cast<size_t>(b) * s.in_h * row_stride;
    float* out = output + static_cast<size_t>(b) * pixels * s.out_c;
    RawSum* raw = reinterpret_cast<RawSum*>(out);
    for (int p = 0; p < pixels; p += 3) {
      // A short last group repeats its last pixel; the copies are not stored.
      const int live = pixels - p < 3 ? pixels - p : 3;
      const int16_t* corner[3];
      for (int j = 0; j < 3; ++j) {
        const int q = p + (j < live ? j : live - 1);
        const int oy = q / out_w, ox = q % out_w;
        corner[j] = image + static_cast<size_t>(oy) * s.stride * row_stride +
                    static_cast<size_t>(ox) * s.stride * s.in_c;
        if (gathers) gather(corner[j], row_stride, s.kernel_h, run, xs + 8 * j);
      }
      RawSum* at = raw + static_cast<size_t>(p) * s.out_c;
      if (live == 1 && gathers) {
        // One pixel left over: a dense layer over its patch, gathered contiguously (two thirds
        // of a three-pixel tile would be wasted).
        for (int ky = 0; ky < s.kernel_h; ++ky)
          for (int i = 0; i < run; ++i)
            xs[ky * run + i] = corner[0][ky * row_stride + i];
        all_rows(xs, patch, weights, s.out_c, at);
        continue;
      }
      if (gathers && live == 3 && s.out_c % 2 == 0 && tail == 0 && groups > 0) {
        pairs_gathered(xs, groups, weights, patch, s.out_c / 2, at,
                       static_cast<size_t>(s.out_c) * sizeof(int32_t));
        continue;
      }
      for (int oc = 0; oc < s.out_c; oc += 2) {
        // An odd last channel is computed twice; the copy is not stored.
        const int c1 = oc + 1 < s.out_c ? oc + 1 : oc;
        const int8_t* w0 = weights + static_cast<size_t>(oc) * patch;
        const int8_t* w1 = weights + static_cast<size_t>(c1) * patch;
        int32_t t[6];
        if (gathers) {
          tile_gathered(xs, groups, tail, w0, w1, t);
        } else {
          tile_by_rows(corner, row_stride, s.kernel_h, run, w0, w1, t);
        }
        for (int j = 0; j < live; ++j) {
          at[j * s.out_c + oc] = t[j];
          if (c1 != oc) at[j * s.out_c + c1] = t[3 + j];
        }
      }
    }
    finish(pixels, s.out_c, input_scale, w_scales, bias, relu, out);
  }
  return true;
}

bool s16_dense_cortexm_mve(int batch, int in, int out, const int16_t* x, float x_scale,
                           const int8_t* weights, const float* w_scales, const float* bias,
                           bool relu, float* y, void*, size_t) {
  for (int b = 0; b < batch; ++b) {
    const int16_t* row_in = x + static_cast<size_t>(b) * in;
    float* yb = y + static_cast<size_t>(b) * out;
    // The raw sums first, in y itself, then the epilogue in place.
    RawSum* sums = reinterpret_cast<RawSum*>(yb);
    all_rows(row_in, in, weights, out, sums);
    for (int o = 0; o < out; ++o)
      yb[o] = s16_epilogue(sums[o], x_scale * w_scales[o], bias, o, relu);
  }
  return true;
}

}  // namespace rls::kernels::internal
