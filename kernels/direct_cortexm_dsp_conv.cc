// The int16-activation convolutions (kernels/direct_s16.h) on the ARMv7E-M DSP extension
// (Cortex-M4/M7, __ARM_FEATURE_DSP), CMSIS-NN style: SMLAD multiplies two pairs of int16 and adds
// both products to an int32 accumulator in one instruction, wrapping like the reference's sums.
// The loops are inline assembly: at -Os GCC split the weight loads and spilled the accumulators,
// and with every register taken by a tile it kept the loops' state on the stack. The dense layers
// are in direct_cortexm_dsp_dense.cc, what both use in direct_cortexm_dsp_internal.h.
//
// int8 weights need widening to int16 before SMLAD (SXTB16 takes bytes 0 and 2, or 1 and 3, so a
// natural-order pair also needs a PKHBT/PKHTB). Each weight of a convolution is used at every
// output pixel, so the weights of four output channels are widened once into scratch
// (4 x patch int16) and then every pixel reads them as ready pairs: a 4x1 tile (four channels, one
// pixel, the four sums in registers) per two groups of four k takes one LDM of four activation
// words, four LDM of four weight words and 16 SMLAD, 32 MACs in 21 instructions. Tiles of two
// pixels (2x2, 4x2) would share the weight loads but need more than the 14 registers. The loop
// over pixels and kernel rows and the epilogue are one block of assembly, one version per kind
// of kernel row (8 int16, 128 and 192 unrolled whole, other multiples of 8 or of 4).
// Shapes outside what these loops assume (a kernel row's run of kw * in_c not a multiple of 4,
// activations not 4-byte aligned) return false and run the reference.
#include "kernels/direct_cortexm_dsp_internal.h"

namespace rls::kernels::internal {
namespace {

using cortexm_dsp::Word;

// Four channels' weights (rows c[0..3] of patch int8) as int16 in groups of four k:
// words [8g + 2j, 8g + 2j + 1] = channel j's pairs (w0, w1), (w2, w3) of group g. In assembly:
// GCC's version reloaded the row pointers and stored word by word, 61 instructions a group
// against 24 here (four LDR, four times SXTB16 x2 + PKHBT + PKHTB, two STM, compare and branch).
// LDR takes the rows' unaligned addresses; the scratch is 8-byte aligned for the STM.
void widen_channels(const int8_t* const* c, int patch, Word* out) {
  const int8_t* p0 = c[0];
  const int8_t* p1 = c[1];
  const int8_t* p2 = c[2];
  const int8_t* p3 = c[3];
  const Word* end = out + 2 * patch;
  uint32_t v, t;
  __asm__ volatile(
      "1:\n\t"
      "ldr    %[v], [%[p0]], #4\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "pkhbt  r8, %[t], %[v], lsl #16\n\t"
      "pkhtb  r9, %[v], %[t], asr #16\n\t"
      "ldr    %[v], [%[p1]], #4\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "pkhbt  r10, %[t], %[v], lsl #16\n\t"
      "pkhtb  r11, %[v], %[t], asr #16\n\t"
      "stm    %[out]!, {r8, r9, r10, r11}\n\t"
      "ldr    %[v], [%[p2]], #4\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "pkhbt  r8, %[t], %[v], lsl #16\n\t"
      "pkhtb  r9, %[v], %[t], asr #16\n\t"
      "ldr    %[v], [%[p3]], #4\n\t"
      "sxtb16 %[t], %[v]\n\t"
      "sxtb16 %[v], %[v], ror #8\n\t"
      "pkhbt  r10, %[t], %[v], lsl #16\n\t"
      "pkhtb  r11, %[v], %[t], asr #16\n\t"
      "stm    %[out]!, {r8, r9, r10, r11}\n\t"
      "cmp    %[out], %[end]\n\t"
      "bne    1b"
      : [p0] "+r"(p0), [p1] "+r"(p1), [p2] "+r"(p2), [p3] "+r"(p3), [out] "+r"(out), [v] "=&r"(v),
        [t] "=&r"(t)
      : [end] "r"(end)
      : "r8", "r9", "r10", "r11", "cc", "memory");
}

// The convolutions' loop over pixels, a 4x1 tile (four channels, one pixel) each, is one block
// of assembly: in C, with every register taken by the tile, GCC kept the loop's state on the
// stack and moved the accumulators around every kernel row, 85 (conv1) to 200 (conv2)
// instructions a tile besides the MACs; here 33 a tile (zero sums, epilogue, next pixel) and 5 a
// kernel row. The state that does not fit the registers is read from memory operands.
// Registers: four accumulators, the activation and weight pointers (GCC's choice), r0-r3 the
// activations (and the state once they are free), r8-r11 the weights (LDM wants them in order).
//
// Two groups of four k (32 MACs in 21 instructions): one LDM of four activation words, four LDM of
// four weight words (the words of group g: channel j's pairs at 8g + 2j), 16 SMLAD.
#define RLS_DSP_PAIR                    \
  "ldm   %[x]!, {r0, r1, r2, r3}\n\t"   \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s0], r8, r0, %[s0]\n\t"      \
  "smlad %[s0], r9, r1, %[s0]\n\t"      \
  "smlad %[s1], r10, r0, %[s1]\n\t"     \
  "smlad %[s1], r11, r1, %[s1]\n\t"     \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s2], r8, r0, %[s2]\n\t"      \
  "smlad %[s2], r9, r1, %[s2]\n\t"      \
  "smlad %[s3], r10, r0, %[s3]\n\t"     \
  "smlad %[s3], r11, r1, %[s3]\n\t"     \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s0], r8, r2, %[s0]\n\t"      \
  "smlad %[s0], r9, r3, %[s0]\n\t"      \
  "smlad %[s1], r10, r2, %[s1]\n\t"     \
  "smlad %[s1], r11, r3, %[s1]\n\t"     \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s2], r8, r2, %[s2]\n\t"      \
  "smlad %[s2], r9, r3, %[s2]\n\t"      \
  "smlad %[s3], r10, r2, %[s3]\n\t"     \
  "smlad %[s3], r11, r3, %[s3]\n\t"
// One group of four k (16 MACs in 11 instructions): LDRD of two activation words.
#define RLS_DSP_GROUP                   \
  "ldrd  r0, r1, [%[x]], #8\n\t"        \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s0], r8, r0, %[s0]\n\t"      \
  "smlad %[s0], r9, r1, %[s0]\n\t"      \
  "smlad %[s1], r10, r0, %[s1]\n\t"     \
  "smlad %[s1], r11, r1, %[s1]\n\t"     \
  "ldm   %[w]!, {r8, r9, r10, r11}\n\t" \
  "smlad %[s2], r8, r0, %[s2]\n\t"      \
  "smlad %[s2], r9, r1, %[s2]\n\t"      \
  "smlad %[s3], r10, r0, %[s3]\n\t"     \
  "smlad %[s3], r11, r1, %[s3]\n\t"
// A pixel starts with zero sums and the first weight.
#define RLS_DSP_PIXEL_START \
  "1:\n\t"                  \
  "mov   %[s0], #0\n\t"     \
  "mov   %[s1], #0\n\t"     \
  "mov   %[s2], #0\n\t"     \
  "mov   %[s3], #0\n\t"     \
  "ldr   %[w], %[wide]\n\t"
// ... and ends with s16_epilogue's expression on the four sums, float(sum) * scale + shift, then
// ReLU as VMAXNM with +0: maxNum(v, +0) is v for v > 0 and +0 for -0, negatives and NaN, exactly
// s16_epilogue's !(v > 0) -> 0. Then the next pixel: x is past the last kernel row, `back` takes
// it to the next pixel's first. VMAXNM is FPv5's (the M7's double-precision FPU, every v8-M FPU);
// without it (a Cortex-M4's FPv4, no FPU) the four int32 sums are stored instead and C applies the
// epilogue (RLS_DSP_FP_EPILOGUE 0).
#if defined(__ARM_FP) && (__ARM_FP & 4) && ((__ARM_FP & 8) || __ARM_ARCH >= 8)
#define RLS_DSP_FP_EPILOGUE 1
#define RLS_DSP_PIXEL_STORE         \
  "vmov  s0, s1, %[s0], %[s1]\n\t"  \
  "vmov  s2, s3, %[s2], %[s3]\n\t"  \
  "vcvt.f32.s32 s0, s0\n\t"         \
  "vcvt.f32.s32 s1, s1\n\t"         \
  "vcvt.f32.s32 s2, s2\n\t"         \
  "vcvt.f32.s32 s3, s3\n\t"         \
  "vmul.f32 s0, s0, %[c0]\n\t"      \
  "vmul.f32 s1, s1, %[c1]\n\t"      \
  "vmul.f32 s2, s2, %[c2]\n\t"      \
  "vmul.f32 s3, s3, %[c3]\n\t"      \
  "vadd.f32 s0, s0, %[h0]\n\t"      \
  "vadd.f32 s1, s1, %[h1]\n\t"      \
  "vadd.f32 s2, s2, %[h2]\n\t"      \
  "vadd.f32 s3, s3, %[h3]\n\t"      \
  "vmaxnm.f32 s0, s0, %[floor]\n\t" \
  "vmaxnm.f32 s1, s1, %[floor]\n\t" \
  "vmaxnm.f32 s2, s2, %[floor]\n\t" \
  "vmaxnm.f32 s3, s3, %[floor]\n\t" \
  "ldr   r0, %[out]\n\t"            \
  "vstm  r0, {s0, s1, s2, s3}\n\t"
#define RLS_DSP_FP_OPERANDS                                                                   \
  , [c0] "t"(g.scale[0]), [c1] "t"(g.scale[1]), [c2] "t"(g.scale[2]), [c3] "t"(g.scale[3]),   \
      [h0] "t"(g.shift[0]), [h1] "t"(g.shift[1]), [h2] "t"(g.shift[2]), [h3] "t"(g.shift[3]), \
      [floor] "t"(floor)                                                                      \
      : "r0", "r1", "r2", "r3", "r8", "r9", "r10", "r11", "s0", "s1", "s2", "s3", "cc", "memory"
#else
#define RLS_DSP_FP_EPILOGUE 0
#define RLS_DSP_PIXEL_STORE   \
  "ldr   r0, %[out]\n\t"      \
  "str   %[s0], [r0]\n\t"     \
  "str   %[s1], [r0, #4]\n\t" \
  "str   %[s2], [r0, #8]\n\t" \
  "str   %[s3], [r0, #12]\n\t"
#define RLS_DSP_FP_OPERANDS \
  : "r0", "r1", "r2", "r3", "r8", "r9", "r10", "r11", "cc", "memory"
#endif
#define RLS_DSP_PIXEL_END     \
  RLS_DSP_PIXEL_STORE         \
  "ldr   r1, %[out_step]\n\t" \
  "add   r0, r0, r1\n\t"      \
  "str   r0, %[out]\n\t"      \
  "ldr   r1, %[back]\n\t"     \
  "add   %[x], %[x], r1\n\t"  \
  "ldr   r1, %[out_end]\n\t"  \
  "cmp   r0, r1\n\t"          \
  "bne   1b\n\t"
#define RLS_DSP_PIXEL_OPERANDS                                                                 \
  : [s0] "=&r"(s0), [s1] "=&r"(s1), [s2] "=&r"(s2), [s3] "=&r"(s3), [x] "+r"(x), [w] "=&r"(w), \
    [out] "+m"(out), [end] "=m"(end)                                                           \
  : [wide] "m"(wide), [wend] "m"(wend), [run] "m"(run_bytes), [step] "m"(step_bytes),           \
    [kh] "m"(kh), [back] "m"(back), [out_step] "m"(out_step),                                  \
    [out_end] "m"(out_end) RLS_DSP_FP_OPERANDS
// Kernel rows of any run: the row's end is kept in memory.
#define RLS_DSP_BY_ROWS(body)                 \
  __asm__ volatile(RLS_DSP_PIXEL_START        \
                   "2:\n\t"                   \
                   "ldr   r0, %[run]\n\t"     \
                   "add   r0, r0, %[x]\n\t"   \
                   "str   r0, %[end]\n\t"     \
                   "3:\n\t" body              \
                   "ldr   r0, %[end]\n\t"     \
                   "cmp   %[x], r0\n\t"       \
                   "bne   3b\n\t"             \
                   "ldr   r0, %[step]\n\t"    \
                   "add   %[x], %[x], r0\n\t" \
                   "ldr   r0, %[wend]\n\t"    \
                   "cmp   %[w], r0\n\t"       \
                   "bne   2b\n\t" RLS_DSP_PIXEL_END RLS_DSP_PIXEL_OPERANDS)
// Kernel rows of exactly two groups (conv1: 8 x 1 channel): no end of row, the row step in r2,
// the rows counted down in r3 (`count_down` takes as many as `rows` holds).
#define RLS_DSP_SHORT_ROWS(rows, count_down) \
  __asm__ volatile(RLS_DSP_PIXEL_START       \
                   "ldr   r2, %[step]\n\t"   \
                   "ldr   r3, %[kh]\n\t"     \
                   "2:\n\t" rows count_down  \
                   "bne   2b\n\t" RLS_DSP_PIXEL_END RLS_DSP_PIXEL_OPERANDS)
#define RLS_DSP_SHORT_ROW RLS_DSP_GROUP RLS_DSP_GROUP "add   %[x], %[x], r2\n\t"

// The epilogue's constants of a group of four output channels: input_scale * w_scales[c] and
// the bias (0 without one).
struct ChannelGroup {
  float scale[4], shift[4];
};

// The layer's constants for the pixel loop, byte steps.
struct PixelSteps {
  uint32_t run_bytes;   // one kernel row's activations
  uint32_t step_bytes;  // from the end of a row's activations to the start of the next row's
  int32_t back;         // from past the last kernel row to the next pixel's first
  uint32_t out_step;    // from a pixel's outputs to the next pixel's
};

// A kernel row of exactly 16 or 24 pairs (conv2, conv3), unrolled whole: no end of row.
#define RLS_DSP_WHOLE_ROWS(body)                                  \
  __asm__ volatile(RLS_DSP_PIXEL_START "2:\n\t" body              \
                                       "ldr   r0, %[step]\n\t"    \
                                       "add   %[x], %[x], r0\n\t" \
                                       "ldr   r0, %[wend]\n\t"    \
                                       "cmp   %[w], r0\n\t"       \
                                       "bne   2b\n\t" RLS_DSP_PIXEL_END RLS_DSP_PIXEL_OPERANDS)

enum class PixelLoop { kRow16, kRow24, kPairs1, kGroups1, kShortRows4, kShortRows1 };

// `count` pixels of one output row from the one whose patch starts at `corner`, their outputs
// (four floats each) from `output` on, steps.out_step bytes apart.
template <PixelLoop kLoop>
void conv_pixels(const int16_t* corner, int count, float* output, const PixelSteps& steps, int kh,
                 const Word* wide, int patch, const ChannelGroup& g, bool relu) {
  // Locals: the memory operands are then addressed from sp, no register needed.
  const Word* x = reinterpret_cast<const Word*>(corner);
  const Word* const wend = wide + 2 * patch;
  const uint32_t run_bytes = steps.run_bytes, step_bytes = steps.step_bytes;
  const int32_t back = steps.back;
  const uint32_t out_step = steps.out_step;
  float* out = output;
  float* const out_end = reinterpret_cast<float*>(reinterpret_cast<uintptr_t>(output) +
                                                  static_cast<uint32_t>(count) * out_step);
  // VMAXNM's second operand: +0 is ReLU (above); without it a quiet NaN, which maxNum treats as
  // missing: VMAXNM(v, qNaN) is v, bit for bit, for every v, a NaN v included (two NaNs give the
  // first, already quiet, or the default NaN under FPSCR.DN, which v then is already). So there is
  // no branch per pixel.
#if RLS_DSP_FP_EPILOGUE
  const float floor = relu ? 0.0f : __builtin_nanf("");
#endif
  const Word* w;
  uint32_t end;
  int32_t s0, s1, s2, s3;
  if constexpr (kLoop == PixelLoop::kRow16) {
    RLS_DSP_WHOLE_ROWS(RLS_DSP_REP8(RLS_DSP_REP2(RLS_DSP_PAIR)));
  } else if constexpr (kLoop == PixelLoop::kRow24) {
    RLS_DSP_WHOLE_ROWS(RLS_DSP_REP8(RLS_DSP_REP2(RLS_DSP_PAIR) RLS_DSP_PAIR));
  } else if constexpr (kLoop == PixelLoop::kPairs1) {
    RLS_DSP_BY_ROWS(RLS_DSP_PAIR);
  } else if constexpr (kLoop == PixelLoop::kGroups1) {
    RLS_DSP_BY_ROWS(RLS_DSP_GROUP);
  } else if constexpr (kLoop == PixelLoop::kShortRows4) {
    RLS_DSP_SHORT_ROWS(RLS_DSP_REP4(RLS_DSP_SHORT_ROW), "subs  r3, r3, #4\n\t");
  } else {
    RLS_DSP_SHORT_ROWS(RLS_DSP_SHORT_ROW, "subs  r3, r3, #1\n\t");
  }
}

#undef RLS_DSP_PAIR
#undef RLS_DSP_GROUP
#undef RLS_DSP_PIXEL_START
#undef RLS_DSP_PIXEL_END
#undef RLS_DSP_PIXEL_OPERANDS
#undef RLS_DSP_PIXEL_STORE
#undef RLS_DSP_FP_OPERANDS
#undef RLS_DSP_BY_ROWS
#undef RLS_DSP_WHOLE_ROWS
#undef RLS_DSP_SHORT_ROWS
#undef RLS_DSP_SHORT_ROW

using PixelFn = void (*)(const int16_t*, int, float*, const PixelSteps&, int, const Word*, int,
                         const ChannelGroup&, bool);

// Every output row of one channel group. A ragged last group (live < 4: its copies of the last
// channel are not stored) runs pixel by pixel into a buffer of four, as does every group where
// the assembly stores the int32 sums (RLS_DSP_FP_EPILOGUE 0).
void conv_channel_group(PixelFn pixels, const Conv2dShape& s, const int16_t* input,
                        const PixelSteps& steps, const Word* wide, const ChannelGroup& g, int live,
                        bool relu, float* output) {
  const size_t row_stride = static_cast<size_t>(s.in_w) * s.in_c;
  const size_t pixel_step = static_cast<size_t>(s.stride) * s.in_c;
  const int out_h = s.out_h(), out_w = s.out_w();
  float* out = output;
  for (int b = 0; b < s.batch; ++b) {
    const int16_t* image = input + static_cast<size_t>(b) * s.in_h * row_stride;
    for (int oy = 0; oy < out_h; ++oy, out += static_cast<size_t>(out_w) * s.out_c) {
      const int16_t* corner = image + static_cast<size_t>(oy) * s.stride * row_stride;
      if (RLS_DSP_FP_EPILOGUE && live == 4) {
        pixels(corner, out_w, out, steps, s.kernel_h, wide, s.patch(), g, relu);
        continue;
      }
      PixelSteps one = steps;
      one.out_step = 4 * sizeof(float);
      for (int ox = 0; ox < out_w; ++ox) {
        union {
          float f[4];
          int32_t i[4];
        } four;
        pixels(corner + ox * pixel_step, 1, four.f, one, s.kernel_h, wide, s.patch(), g, relu);
        float* o = out + static_cast<size_t>(ox) * s.out_c;
        for (int j = 0; j < live; ++j) {
          // The shift is the bias or 0.0f, what s16_epilogue adds without one.
          o[j] = RLS_DSP_FP_EPILOGUE ? four.f[j]
                                     : s16_epilogue(four.i[j], g.scale[j], &g.shift[j], 0, relu);
        }
      }
    }
  }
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
  PixelSteps steps;
  steps.run_bytes = static_cast<uint32_t>(run * sizeof(int16_t));
  steps.step_bytes = static_cast<uint32_t>((row_stride - run) * sizeof(int16_t));
  steps.back = static_cast<int32_t>(
      (static_cast<int64_t>(s.stride) * s.in_c - static_cast<int64_t>(s.kernel_h) * row_stride) *
      static_cast<int64_t>(sizeof(int16_t)));
  steps.out_step = static_cast<uint32_t>(s.out_c * sizeof(float));
  const int groups = run / 4;
  PixelFn pixels = conv_pixels<PixelLoop::kGroups1>;
  if (groups == 2) {
    pixels = s.kernel_h % 4 == 0 ? conv_pixels<PixelLoop::kShortRows4>
                                 : conv_pixels<PixelLoop::kShortRows1>;
  } else if (groups == 32) {
    pixels = conv_pixels<PixelLoop::kRow16>;
  } else if (groups == 48) {
    pixels = conv_pixels<PixelLoop::kRow24>;
  } else if (groups % 2 == 0) {
    pixels = conv_pixels<PixelLoop::kPairs1>;
  }
  for (int oc = 0; oc < s.out_c; oc += 4) {
    // A ragged last group repeats its last channel; the copies' sums are not stored.
    const int8_t* rows[4];
    ChannelGroup g;
    for (int j = 0; j < 4; ++j) {
      const int channel = oc + j < s.out_c ? oc + j : s.out_c - 1;
      rows[j] = weights + static_cast<size_t>(channel) * patch;
      g.scale[j] = input_scale * w_scales[channel];
      g.shift[j] = bias != nullptr ? bias[channel] : 0.0f;
    }
    const int live = s.out_c - oc < 4 ? s.out_c - oc : 4;
    widen_channels(rows, patch, wide);
    conv_channel_group(pixels, s, input, steps, wide, g, live, relu, output + oc);
  }
  return true;
}

}  // namespace rls::kernels::internal

#undef RLS_DSP_REP2
#undef RLS_DSP_REP4
#undef RLS_DSP_REP8
