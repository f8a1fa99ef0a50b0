// The int16-activation layers (kernels/direct_s16.h): argument checks, scratch queries and the
// choice of path, and the host SIMD paths' one portable driver (the table's s16_conv2d and
// s16_dense entries there): per output pixel, gather the patch's kh contiguous runs into a
// contiguous int16 row of scratch, then the path's int16 x int8 GEMV micro-kernel over the output
// channels (the same micro-kernel runs the dense layers on the input row in place). The Cortex-M
// DSP path has its own loops (direct_cortexm_dsp_conv.cc, direct_cortexm_dsp_dense.cc).
#include <cstring>

#include "kernels/direct_s16.h"
#include "kernels/direct_s16_internal.h"
#include "kernels/kernel_table.h"
#include "kernels/scratch_check.h"

namespace rls::kernels {
namespace {

// Output channels per GEMV call: the int32 sums live on the stack.
constexpr int kRowsPerCall = 64;

// kernels/scratch_check.h's rule, and the 8-byte alignment the int16 rows are read with.
Status check_scratch(const char* what, const void* scratch, size_t have, size_t need) {
  RLS_RETURN_IF_ERROR(internal::check_scratch(what, scratch, have, need));
  if (reinterpret_cast<uintptr_t>(scratch) % 8 != 0) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: scratch not 8-byte aligned", what);
  }
  return Status::Ok();
}

// internal::s16_epilogue over a block of rows, written branch-free so that compilers vectorise
// it: `v > 0 ? v : 0` is the epilogue's `!(v > 0) -> 0` (NaN and -0 give +0 in both).
void apply(int rows, const int32_t* sums, float input_scale, const float* w_scales,
           const float* bias, int first, bool relu, float* out) {
  float* o = out + first;
  const float* ws = w_scales + first;
  if (bias != nullptr) {
    const float* b = bias + first;
    for (int r = 0; r < rows; ++r)
      o[r] = static_cast<float>(sums[r]) * (input_scale * ws[r]) + b[r];
  } else {
    for (int r = 0; r < rows; ++r)
      o[r] = static_cast<float>(sums[r]) * (input_scale * ws[r]) + 0.0f;
  }
  if (relu) {
    for (int r = 0; r < rows; ++r)
      o[r] = o[r] > 0 ? o[r] : 0.0f;
  }
}

// Copies n int16 (a patch's kernel row): whole 16-byte blocks by fixed-size copies the compiler
// inlines, the rest one by one (a library memcpy call costs more than these short rows).
void copy_run(int16_t* dst, const int16_t* src, int n) {
  int i = 0;
  for (; i + 8 <= n; i += 8)
    std::memcpy(dst + i, src + i, 16);
  for (; i < n; ++i)
    dst[i] = src[i];
}

}  // namespace

namespace internal {

bool s16_conv2d_gathered(const Conv2dShape& s, const int16_t* input, float input_scale,
                         const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                         float* output, void* scratch, size_t) {
  const S16s8GemvFn gemv = kernel_table().s16s8_gemv.fn;
  int16_t* patch = static_cast<int16_t*>(scratch);
  const int out_h = s.out_h(), out_w = s.out_w();
  const int run = s.kernel_w * s.in_c;
  const int k = s.patch();
  const size_t row_stride = static_cast<size_t>(s.in_w) * s.in_c;
  int32_t sums[kRowsPerCall];
  for (int b = 0; b < s.batch; ++b) {
    const int16_t* image = input + static_cast<size_t>(b) * s.in_h * row_stride;
    for (int oy = 0; oy < out_h; ++oy)
      for (int ox = 0; ox < out_w; ++ox) {
        const int16_t* corner = image + static_cast<size_t>(oy) * s.stride * row_stride +
                                static_cast<size_t>(ox) * s.stride * s.in_c;
        for (int ky = 0; ky < s.kernel_h; ++ky)
          copy_run(patch + ky * run, corner + ky * row_stride, run);
        float* out = output + ((static_cast<size_t>(b) * out_h + oy) * out_w + ox) * s.out_c;
        for (int oc = 0; oc < s.out_c; oc += kRowsPerCall) {
          const int rows = s.out_c - oc < kRowsPerCall ? s.out_c - oc : kRowsPerCall;
          gemv(rows, k, patch, weights + static_cast<size_t>(oc) * k, sums);
          apply(rows, sums, input_scale, w_scales, bias, oc, relu, out);
        }
      }
  }
  return true;
}

bool s16_dense_gathered(int batch, int in, int out, const int16_t* x, float x_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* y, void*, size_t) {
  const S16s8GemvFn gemv = kernel_table().s16s8_gemv.fn;
  int32_t sums[kRowsPerCall];
  for (int b = 0; b < batch; ++b) {
    const int16_t* row = x + static_cast<size_t>(b) * in;
    for (int o = 0; o < out; o += kRowsPerCall) {
      const int rows = out - o < kRowsPerCall ? out - o : kRowsPerCall;
      gemv(rows, in, row, weights + static_cast<size_t>(o) * in, sums);
      apply(rows, sums, x_scale, w_scales, bias, o, relu, y + static_cast<size_t>(b) * out);
    }
  }
  return true;
}

}  // namespace internal

size_t s16_conv2d_direct_scratch_bytes(const Conv2dShape& shape) {
  // Host paths: one gathered patch (2 B a value). DSP: four channels' weights widened to int16.
  const size_t patch = shape.patch() > 0 ? static_cast<size_t>(shape.patch()) : 0;
  return 8 * ((patch + 3) / 4 * 4);
}

size_t s16_dense_direct_scratch_bytes(int in, int) {
  // DSP: the input row with its int16 values reordered in pairs (rounded up to whole groups of 4).
  return in > 0 ? 2 * ((static_cast<size_t>(in) + 3) / 4 * 4) : 0;
}

Status s16_conv2d_direct(const Conv2dShape& s, const int16_t* input, float input_scale,
                         const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                         float* output, void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  if (s.pad != 0) {
    return Status::Error(StatusCode::kUnimplemented,
                         "s16 direct conv2d: pad %d, only pad 0 is implemented", s.pad);
  }
  if (input == nullptr || weights == nullptr || w_scales == nullptr || output == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s16 direct conv2d: null input/weights/scales/output");
  }
  RLS_RETURN_IF_ERROR(check_scratch("s16 direct conv2d", scratch, scratch_bytes,
                                    s16_conv2d_direct_scratch_bytes(s)));
  if (!kernel_table().s16_conv2d.fn(s, input, input_scale, weights, w_scales, bias, relu, output,
                                    scratch, scratch_bytes)) {
    s16_conv2d_direct_reference(s, input, input_scale, weights, w_scales, bias, relu, output);
  }
  return Status::Ok();
}

Status s16_dense_direct(int batch, int in, int out, const int16_t* x, float x_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* y, void* scratch, size_t scratch_bytes) {
  if (batch < 1 || in < 1 || out < 1 || x == nullptr || weights == nullptr || w_scales == nullptr ||
      y == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s16_dense_direct: batch %d, in %d, out %d (>= 1), non-null x, w, "
                         "scales, y",
                         batch, in, out);
  }
  RLS_RETURN_IF_ERROR(check_scratch("s16_dense_direct", scratch, scratch_bytes,
                                    s16_dense_direct_scratch_bytes(in, out)));
  if (!kernel_table().s16_dense.fn(batch, in, out, x, x_scale, weights, w_scales, bias, relu, y,
                                   scratch, scratch_bytes)) {
    s16_dense_direct_reference(batch, in, out, x, x_scale, weights, w_scales, bias, relu, y);
  }
  return Status::Ok();
}

}  // namespace rls::kernels
