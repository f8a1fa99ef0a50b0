// The int16-activation dense layers (kernels/direct_s16.h) on the ARMv7E-M DSP extension
// (Cortex-M4/M7, __ARM_FEATURE_DSP), CMSIS-NN style like the convolutions
// (direct_cortexm_dsp_conv.cc; what both use in direct_cortexm_dsp_internal.h): SMLAD multiplies
// two pairs of int16 and adds both products to an int32 accumulator in one instruction, wrapping
// like the reference's sums. The loops are inline assembly: at -Os GCC split the weight loads and
// spilled the accumulators.
//
// Each weight is used once (a convolution's at every pixel), so the input row is reordered
// instead (once per call, in scratch) into the pairs SXTB16 produces, (x0, x2) and (x1, x3); three
// rows share each LDM of four input words, then per row an LDRD of eight weights, four SXTB16 and
// four SMLAD. Weight rows that are not word aligned (LDRD and LDM would fault) take a loop on LDR.
#include <cstring>

#include "kernels/direct_cortexm_dsp_internal.h"

namespace rls::kernels::internal {
namespace {

using cortexm_dsp::Word;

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

}  // namespace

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

#undef RLS_DSP_REP2
#undef RLS_DSP_REP4
#undef RLS_DSP_REP8
