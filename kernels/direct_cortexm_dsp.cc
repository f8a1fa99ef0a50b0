// The int16-activation layers (kernels/direct_s16.h) on the ARMv7E-M DSP extension (Cortex-M4/M7,
// __ARM_FEATURE_DSP), CMSIS-NN style: SMLAD multiplies two pairs of int16 and adds both products
// to an int32 accumulator in one instruction, wrapping like the reference's sums. The loops are
// inline assembly: at -Os GCC split the weight loads and spilled the accumulators, and with every
// register taken by a tile it kept the loops' state on the stack.
//
// Convolutions: int8 weights need widening to int16 before SMLAD (SXTB16 takes bytes 0 and 2,
// or 1 and 3, so a natural-order pair also needs a PKHBT/PKHTB). Each weight of a convolution is
// used at every output pixel, so the weights of four output channels are widened once into scratch
// (4 x patch int16) and then every pixel reads them as ready pairs: a 4x1 tile (four channels, one
// pixel, the four sums in registers) per two groups of four k takes one LDM of four activation
// words, four LDM of four weight words and 16 SMLAD, 32 MACs in 21 instructions. Tiles of two
// pixels (2x2, 4x2) would share the weight loads but need more than the 14 registers. The loop
// over pixels and kernel rows and the epilogue are one block of assembly, one version per kind
// of kernel row (8 int16, 128 and 192 unrolled whole, other multiples of 8 or of 4).
// Dense layers: each weight is used once, so the input row is reordered instead (once per call, in
// scratch) into the pairs SXTB16 produces, (x0, x2) and (x1, x3); three rows share each LDM of four
// input words, then per row an LDRD of eight weights, four SXTB16 and four SMLAD.
// Shapes outside what these loops assume (a kernel row's run of kw * in_c not a multiple of 4,
// activations not 4-byte aligned) return false and run the reference; dense weight rows that are
// not word aligned (LDRD and LDM would fault) take a loop on LDR.
#include <arm_acle.h>

#include <cstring>

#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal {
namespace {

// Words read from int16 or int8 arrays: may_alias keeps the accesses legal, aligned(4) lets the
// compiler pair them into LDRD.
typedef uint32_t __attribute__((may_alias, aligned(4))) Word;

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

// The unrolled bodies are spelled out: with .rept GCC would count a block as one instruction and
// place its own short branches around it out of range.
#define RLS_DSP_REP2(s) s s
#define RLS_DSP_REP4(s) RLS_DSP_REP2(s) RLS_DSP_REP2(s)
#define RLS_DSP_REP8(s) RLS_DSP_REP4(s) RLS_DSP_REP4(s)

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

// Four dense rows over `groups` groups of four k, for weight rows that are not word aligned. Rows
// 1 and 3 are addressed from rows 0 and 2 plus the row length, so the loop fits the registers: per
// group one LDRD of the reordered input, then per row one LDR of four weights, two SXTB16 and two
// SMLAD; compare and branch: 23 instructions for 16 MACs.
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

// Dense rows over `pairs` pairs of groups of four k, rows word-aligned. Per pair: one LDM of the
// reordered input's four words, then per row one LDRD of eight weights, four SXTB16 and four
// SMLAD (RLS_DSP_ROW_A, _B, _C). Three rows: 28 instructions for 24 MACs, four pairs unrolled per
// loop test (115 instructions for 96 MACs, 1.20 a MAC; the loop's end is read from memory, every
// register being taken). Two rows for the rest of the layer: 19 for 16 MACs, 78 for 64 with
// four pairs unrolled. Against rows_4 the weights come two words a load and the input one LDM a
// pair of groups; four rows would need a pointer more than there are registers.
#define RLS_DSP_ROW_A                    \
  "ldrd   %[wa], %[wb], [%[w0]], #8\n\t" \
  "sxtb16 %[t], %[wa]\n\t"               \
  "sxtb16 %[wa], %[wa], ror #8\n\t"      \
  "smlad  %[a], %[t], r8, %[a]\n\t"      \
  "smlad  %[a], %[wa], r9, %[a]\n\t"     \
  "sxtb16 %[t], %[wb]\n\t"               \
  "sxtb16 %[wb], %[wb], ror #8\n\t"      \
  "smlad  %[a], %[t], r10, %[a]\n\t"     \
  "smlad  %[a], %[wb], r11, %[a]\n\t"
#define RLS_DSP_ROW_B                    \
  "ldrd   %[wa], %[wb], [%[w1]], #8\n\t" \
  "sxtb16 %[t], %[wa]\n\t"               \
  "sxtb16 %[wa], %[wa], ror #8\n\t"      \
  "smlad  %[b], %[t], r8, %[b]\n\t"      \
  "smlad  %[b], %[wa], r9, %[b]\n\t"     \
  "sxtb16 %[t], %[wb]\n\t"               \
  "sxtb16 %[wb], %[wb], ror #8\n\t"      \
  "smlad  %[b], %[t], r10, %[b]\n\t"     \
  "smlad  %[b], %[wb], r11, %[b]\n\t"
#define RLS_DSP_ROW_C                    \
  "ldrd   %[wa], %[wb], [%[w2]], #8\n\t" \
  "sxtb16 %[t], %[wa]\n\t"               \
  "sxtb16 %[wa], %[wa], ror #8\n\t"      \
  "smlad  %[c], %[t], r8, %[c]\n\t"      \
  "smlad  %[c], %[wa], r9, %[c]\n\t"     \
  "sxtb16 %[t], %[wb]\n\t"               \
  "sxtb16 %[wb], %[wb], ror #8\n\t"      \
  "smlad  %[c], %[t], r10, %[c]\n\t"     \
  "smlad  %[c], %[wb], r11, %[c]\n\t"
#define RLS_DSP_X_PAIR "ldm    %[xp]!, {r8, r9, r10, r11}\n\t"

// The ragged end of a dense row, [from, k), in C.
uint32_t dense_tail(int from, int k, const int16_t* x, const int8_t* w) {
  uint32_t t = 0;
  for (int p = from; p < k; ++p)
    t += static_cast<uint32_t>(int32_t{x[p]} * int32_t{w[p]});
  return t;
}

template <int kPairs>
inline void rows_3(const Word* xp, int pairs, const Word* w0, const Word* w1, const Word* w2,
                   int32_t* sums) {
  const Word* const end = xp + 4 * pairs;
  int32_t a = 0, b = 0, c = 0;
  uint32_t wa, wb, t;
#define RLS_DSP_PAIR RLS_DSP_X_PAIR RLS_DSP_ROW_A RLS_DSP_ROW_B RLS_DSP_ROW_C
#define RLS_DSP_ROWS(body)                                                                      \
  __asm__ volatile("1:\n\t" body                                                                \
                   "ldr    %[t], %[end]\n\t"                                                    \
                   "cmp    %[xp], %[t]\n\t"                                                     \
                   "bne    1b"                                                                  \
                   : [a] "+r"(a), [b] "+r"(b), [c] "+r"(c), [xp] "+r"(xp), [w0] "+r"(w0),       \
                     [w1] "+r"(w1), [w2] "+r"(w2), [wa] "=&r"(wa), [wb] "=&r"(wb), [t] "=&r"(t) \
                   : [end] "m"(end)                                                             \
                   : "r8", "r9", "r10", "r11", "cc", "memory")
  static_assert(kPairs == 1 || kPairs == 4, "");
  if constexpr (kPairs == 4) {
    RLS_DSP_ROWS(RLS_DSP_REP4(RLS_DSP_PAIR));
  } else {
    RLS_DSP_ROWS(RLS_DSP_PAIR);
  }
#undef RLS_DSP_ROWS
#undef RLS_DSP_PAIR
  sums[0] = a;
  sums[1] = b;
  sums[2] = c;
}

template <int kPairs>
inline void rows_2(const Word* xp, int pairs, const Word* w0, const Word* w1, int32_t* sums) {
  const Word* const end = xp + 4 * pairs;
  int32_t a = 0, b = 0;
  uint32_t wa, wb, t;
#define RLS_DSP_PAIR RLS_DSP_X_PAIR RLS_DSP_ROW_A RLS_DSP_ROW_B
#define RLS_DSP_ROWS(body)                                                                  \
  __asm__ volatile("1:\n\t" body                                                            \
                   "cmp    %[xp], %[end]\n\t"                                               \
                   "bne    1b"                                                              \
                   : [a] "+r"(a), [b] "+r"(b), [xp] "+r"(xp), [w0] "+r"(w0), [w1] "+r"(w1), \
                     [wa] "=&r"(wa), [wb] "=&r"(wb), [t] "=&r"(t)                           \
                   : [end] "r"(end)                                                         \
                   : "r8", "r9", "r10", "r11", "cc", "memory")
  static_assert(kPairs == 1 || kPairs == 4, "");
  if constexpr (kPairs == 4) {
    RLS_DSP_ROWS(RLS_DSP_REP4(RLS_DSP_PAIR));
  } else {
    RLS_DSP_ROWS(RLS_DSP_PAIR);
  }
#undef RLS_DSP_ROWS
#undef RLS_DSP_PAIR
  sums[0] = a;
  sums[1] = b;
}

#undef RLS_DSP_ROW_A
#undef RLS_DSP_ROW_B
#undef RLS_DSP_ROW_C
#undef RLS_DSP_X_PAIR

#undef RLS_DSP_REP2
#undef RLS_DSP_REP4
#undef RLS_DSP_REP8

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

bool s16_dense_cortexm_dsp(int batch, int in, int out, const int16_t* x, float x_scale,
                           const int8_t* weights, const float* w_scales, const float* bias,
                           bool relu, float* y, void* scratch, size_t scratch_bytes) {
  const int groups = in / 4;
  const int full = groups * 4;
  if (scratch_bytes < 2 * static_cast<size_t>(full)) return false;
  Word* pairs_in = static_cast<Word*>(scratch);
  // LDRD and LDM fault on addresses that are not word aligned, LDR does not.
  const bool rows_aligned = reinterpret_cast<uintptr_t>(weights) % 4 == 0 && in % 4 == 0;
  for (int b = 0; b < batch; ++b) {
    const int16_t* row_in = x + static_cast<size_t>(b) * in;
    // (x0, x2) and (x1, x3) per group of four, the pairs SXTB16 makes of four weight bytes.
    for (int g = 0; g < groups; ++g) {
      uint32_t x01, x23;
      std::memcpy(&x01, row_in + 4 * g, 4);
      std::memcpy(&x23, row_in + 4 * g + 2, 4);
      pairs_in[2 * g] = (x01 & 0xFFFFu) | (x23 << 16);
      pairs_in[2 * g + 1] = (x23 & 0xFFFF0000u) | (x01 >> 16);
    }
    if (rows_aligned) {
      // Blocks of three rows on LDRD, the last one or two rows as a pair (a single row paired
      // with itself, its copy not stored).
      const int pairs = groups / 2;
      const int done = 8 * pairs;  // k the assembly covers, the rest in C below
      const bool unrolled = pairs % 4 == 0;
      float* yb = y + static_cast<size_t>(b) * out;
      for (int o = 0; o < out;) {
        const int n = out - o < 3 ? out - o : 3;
        const int8_t* w0 = weights + static_cast<size_t>(o) * in;
        const int8_t* w1 = n > 1 ? w0 + in : w0;
        const int8_t* w2 = w1 + in;
        const Word* r0 = reinterpret_cast<const Word*>(w0);
        const Word* r1 = reinterpret_cast<const Word*>(w1);
        int32_t sums[3] = {0, 0, 0};
        if (pairs == 0) {
        } else if (n == 3) {
          const Word* r2 = reinterpret_cast<const Word*>(w2);
          unrolled ? rows_3<4>(pairs_in, pairs, r0, r1, r2, sums)
                   : rows_3<1>(pairs_in, pairs, r0, r1, r2, sums);
        } else {
          unrolled ? rows_2<4>(pairs_in, pairs, r0, r1, sums)
                   : rows_2<1>(pairs_in, pairs, r0, r1, sums);
        }
        if (done < in) {
          for (int j = 0; j < n; ++j)
            sums[j] = static_cast<int32_t>(static_cast<uint32_t>(sums[j]) +
                                           dense_tail(done, in, row_in, w0 + j * in));
        }
        for (int j = 0; j < n; ++j, ++o)
          yb[o] = s16_epilogue(sums[j], x_scale * w_scales[o], bias, o, relu);
      }
      continue;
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
        rows_4(pairs_in, groups, w0, w2, in, sums);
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
