// The int16 x int8 GEMV of the host paths' int16 layers, written once: four weight rows at a time
// against one block of x (then the rows left over one at a time), each row's int32 lanes reduced
// and the ragged end of k added by plain loops. Each ISA file gives only its dot-product step as
// a `Step` struct (direct_s16_avx2.cc, direct_s16_avx512_vnni.cc, direct_s16_neon.cc):
//   Acc, X, kBlock           the accumulator and x-block registers, int16 values a step
//   zero(), load_x(x)        a zero accumulator, kBlock values of x
//   mac(acc, xv, w)          acc + the pairwise products of xv and kBlock int8 weights at w
//   Step(k, full, x)         per-call state for the ragged end [full, k)
//   reduce(acc, w_row)       a row's sum (wrapping), its ragged end included if the step takes
//                            it (w_row: the row's first weight)
//   reduce4(acc, w_rows, out)  the same for four rows at once
//   tail_from(full, k)       where the plain loop over the ragged end starts (k: none left)
// S16s8PlainTail gives the last three for a step that leaves the ragged end to the plain loop.
// Integer adds wrap like the reference's uint32 sums, so every path's sums are identical.
// Internal linkage on purpose, as the other *_loops.h: this header is compiled with several ISAs'
// flags. Only the files of kernels/ include it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {
namespace {

inline uint32_t s16s8_tail(int from, int k, const int16_t* x, const int8_t* w) {
  uint32_t s = 0;
  for (int p = from; p < k; ++p)
    s += static_cast<uint32_t>(int32_t{x[p]} * int32_t{w[p]});
  return s;
}

// A step with no per-call state: the ragged end goes to the plain loop, four rows are reduced
// one by one by Derived::reduce(acc, w_row).
template <typename Derived>
struct S16s8PlainTail {
  S16s8PlainTail(int, int, const int16_t*) {}
  static int tail_from(int full, int) { return full; }
  template <typename Acc>
  void reduce4(const Acc (&acc)[4], const int8_t* const (&w)[4], uint32_t (&out)[4]) const {
    for (int i = 0; i < 4; ++i)
      out[i] = Derived::reduce(acc[i], w[i]);
  }
};

// sum[r] = sum_p x[p] * w[r * k + p] for r < rows, int32 wrapping.
template <typename Step>
void s16s8_gemv_loops(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  using Acc = typename Step::Acc;
  const int full = k / Step::kBlock * Step::kBlock;
  const Step step(k, full, x);
  const int tail_from = Step::tail_from(full, k);
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const int8_t* wr[4];
    wr[0] = w + static_cast<size_t>(r) * k;
    wr[1] = wr[0] + k;
    wr[2] = wr[1] + k;
    wr[3] = wr[2] + k;
    Acc acc[4] = {Step::zero(), Step::zero(), Step::zero(), Step::zero()};
    for (int p = 0; p < full; p += Step::kBlock) {
      const typename Step::X xv = Step::load_x(x + p);
      acc[0] = Step::mac(acc[0], xv, wr[0] + p);
      acc[1] = Step::mac(acc[1], xv, wr[1] + p);
      acc[2] = Step::mac(acc[2], xv, wr[2] + p);
      acc[3] = Step::mac(acc[3], xv, wr[3] + p);
    }
    uint32_t s[4];
    step.reduce4(acc, wr, s);
    for (int i = 0; i < 4; ++i)
      sum[r + i] = static_cast<int32_t>(s[i] + s16s8_tail(tail_from, k, x, wr[i]));
  }
  for (; r < rows; ++r) {
    const int8_t* wr = w + static_cast<size_t>(r) * k;
    Acc a = Step::zero();
    for (int p = 0; p < full; p += Step::kBlock)
      a = Step::mac(a, Step::load_x(x + p), wr + p);
    sum[r] = static_cast<int32_t>(step.reduce(a, wr) + s16s8_tail(tail_from, k, x, wr));
  }
}

}  // namespace
}  // namespace rls::kernels::internal
