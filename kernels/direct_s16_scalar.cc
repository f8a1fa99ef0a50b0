// The scalar references of kernels/direct_s16.h: the definition as plain loops. Sums are uint32
// (wrapping, as every SIMD path's integer adds are) and read back as int32.
#include "kernels/direct_s16.h"
#include "kernels/direct_s16_internal.h"

namespace rls::kernels {

void s16_conv2d_direct_reference(const Conv2dShape& s, const int16_t* input, float input_scale,
                                 const int8_t* weights, const float* w_scales, const float* bias,
                                 bool relu, float* output) {
  const int out_h = s.out_h(), out_w = s.out_w();
  for (int b = 0; b < s.batch; ++b)
    for (int oy = 0; oy < out_h; ++oy)
      for (int ox = 0; ox < out_w; ++ox)
        for (int oc = 0; oc < s.out_c; ++oc) {
          uint32_t sum = 0;
          for (int ky = 0; ky < s.kernel_h; ++ky)
            for (int kx = 0; kx < s.kernel_w; ++kx)
              for (int ic = 0; ic < s.in_c; ++ic) {
                const size_t x = ((static_cast<size_t>(b) * s.in_h + oy * s.stride + ky) * s.in_w +
                                  ox * s.stride + kx) *
                                     s.in_c +
                                 ic;
                const size_t k =
                    ((static_cast<size_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c + ic;
                sum += static_cast<uint32_t>(int32_t{input[x]} * int32_t{weights[k]});
              }
          const size_t at = ((static_cast<size_t>(b) * out_h + oy) * out_w + ox) * s.out_c + oc;
          output[at] = internal::s16_epilogue(static_cast<int32_t>(sum), input_scale * w_scales[oc],
                                              bias, oc, relu);
        }
}

void s16_dense_direct_reference(int batch, int in, int out, const int16_t* x, float x_scale,
                                const int8_t* weights, const float* w_scales, const float* bias,
                                bool relu, float* y) {
  for (int b = 0; b < batch; ++b)
    for (int o = 0; o < out; ++o) {
      uint32_t sum = 0;
      for (int i = 0; i < in; ++i)
        sum += static_cast<uint32_t>(int32_t{x[static_cast<size_t>(b) * in + i]} *
                                     int32_t{weights[static_cast<size_t>(o) * in + i]});
      y[static_cast<size_t>(b) * out + o] =
          internal::s16_epilogue(static_cast<int32_t>(sum), x_scale * w_scales[o], bias, o, relu);
    }
}

namespace internal {

bool s16_conv2d_reference_layer(const Conv2dShape& s, const int16_t* input, float input_scale,
                                const int8_t* weights, const float* w_scales, const float* bias,
                                bool relu, float* output, void*, size_t) {
  s16_conv2d_direct_reference(s, input, input_scale, weights, w_scales, bias, relu, output);
  return true;
}

bool s16_dense_reference_layer(int batch, int in, int out, const int16_t* x, float x_scale,
                               const int8_t* weights, const float* w_scales, const float* bias,
                               bool relu, float* y, void*, size_t) {
  s16_dense_direct_reference(batch, in, out, x, x_scale, weights, w_scales, bias, relu, y);
  return true;
}

}  // namespace internal
}  // namespace rls::kernels
