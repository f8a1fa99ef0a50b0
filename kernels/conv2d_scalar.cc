// Direct-loop convolutions: the references the im2col + GEMM passes are tested against. Written
// from the definition, sharing no code with the GEMM path, so one cannot hide a bug of the other.
#include <cstddef>

#include "kernels/conv2d.h"

namespace rls::kernels {
namespace {

Status check(const char* what, const Conv2dShape& s, const void* x, const void* y, const void* z) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  if (x == nullptr || y == nullptr || z == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: null pointer", what);
  }
  return Status::Ok();
}

inline ptrdiff_t nhwc(const Conv2dShape& s, int b, int y, int x, int c) {
  return ((static_cast<ptrdiff_t>(b) * s.in_h + y) * s.in_w + x) * s.in_c + c;
}

inline ptrdiff_t weight_index(const Conv2dShape& s, int oc, int ky, int kx, int ic) {
  return ((static_cast<ptrdiff_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c + ic;
}

inline ptrdiff_t out_index(const Conv2dShape& s, int b, int oy, int ox, int oc) {
  return ((static_cast<ptrdiff_t>(b) * s.out_h() + oy) * s.out_w() + ox) * s.out_c + oc;
}

}  // namespace

Status f32_conv2d_forward_scalar(const Conv2dShape& s, const float* input, const float* weights,
                                 const float* bias, bool relu, float* output) {
  RLS_RETURN_IF_ERROR(check("conv2d forward scalar", s, input, weights, output));
  for (int b = 0; b < s.batch; ++b) {
    for (int oy = 0; oy < s.out_h(); ++oy) {
      for (int ox = 0; ox < s.out_w(); ++ox) {
        for (int oc = 0; oc < s.out_c; ++oc) {
          float acc = 0.0f;
          for (int ky = 0; ky < s.kernel_h; ++ky) {
            const int iy = oy * s.stride - s.pad + ky;
            if (iy < 0 || iy >= s.in_h) continue;
            for (int kx = 0; kx < s.kernel_w; ++kx) {
              const int ix = ox * s.stride - s.pad + kx;
              if (ix < 0 || ix >= s.in_w) continue;
              for (int ic = 0; ic < s.in_c; ++ic) {
                acc += weights[weight_index(s, oc, ky, kx, ic)] * input[nhwc(s, b, iy, ix, ic)];
              }
            }
          }
          if (bias != nullptr) acc += bias[oc];
          if (relu) acc = acc > 0.0f ? acc : 0.0f;
          output[out_index(s, b, oy, ox, oc)] = acc;
        }
      }
    }
  }
  return Status::Ok();
}

Status f32_conv2d_backward_data_scalar(const Conv2dShape& s, const float* grad_output,
                                       const float* weights, float* grad_input) {
  RLS_RETURN_IF_ERROR(check("conv2d backward data scalar", s, grad_output, weights, grad_input));
  // Gather form: each input gradient is the sum over the outputs whose window covers it.
  for (int b = 0; b < s.batch; ++b) {
    for (int iy = 0; iy < s.in_h; ++iy) {
      for (int ix = 0; ix < s.in_w; ++ix) {
        for (int ic = 0; ic < s.in_c; ++ic) {
          float acc = 0.0f;
          for (int ky = 0; ky < s.kernel_h; ++ky) {
            const int ty = iy + s.pad - ky;
            if (ty < 0 || ty % s.stride != 0 || ty / s.stride >= s.out_h()) continue;
            for (int kx = 0; kx < s.kernel_w; ++kx) {
              const int tx = ix + s.pad - kx;
              if (tx < 0 || tx % s.stride != 0 || tx / s.stride >= s.out_w()) continue;
              for (int oc = 0; oc < s.out_c; ++oc) {
                acc += grad_output[out_index(s, b, ty / s.stride, tx / s.stride, oc)] *
                       weights[weight_index(s, oc, ky, kx, ic)];
              }
            }
          }
          grad_input[nhwc(s, b, iy, ix, ic)] = acc;
        }
      }
    }
  }
  return Status::Ok();
}

Status f32_conv2d_backward_filter_scalar(const Conv2dShape& s, const float* input,
                                         const float* grad_output, float* grad_weights,
                                         float* grad_bias) {
  RLS_RETURN_IF_ERROR(check("conv2d backward filter scalar", s, input, grad_output, grad_weights));
  for (int oc = 0; oc < s.out_c; ++oc) {
    for (int ky = 0; ky < s.kernel_h; ++ky) {
      for (int kx = 0; kx < s.kernel_w; ++kx) {
        for (int ic = 0; ic < s.in_c; ++ic) {
          float acc = 0.0f;
          for (int b = 0; b < s.batch; ++b) {
            for (int oy = 0; oy < s.out_h(); ++oy) {
              const int iy = oy * s.stride - s.pad + ky;
              if (iy < 0 || iy >= s.in_h) continue;
              for (int ox = 0; ox < s.out_w(); ++ox) {
                const int ix = ox * s.stride - s.pad + kx;
                if (ix < 0 || ix >= s.in_w) continue;
                acc += grad_output[out_index(s, b, oy, ox, oc)] * input[nhwc(s, b, iy, ix, ic)];
              }
            }
          }
          grad_weights[weight_index(s, oc, ky, kx, ic)] = acc;
        }
      }
    }
    if (grad_bias != nullptr) {
      float acc = 0.0f;
      for (int b = 0; b < s.batch; ++b) {
        for (int oy = 0; oy < s.out_h(); ++oy) {
          for (int ox = 0; ox < s.out_w(); ++ox)
            acc += grad_output[out_index(s, b, oy, ox, oc)];
        }
      }
      grad_bias[oc] = acc;
    }
  }
  return Status::Ok();
}

}  // namespace rls::kernels
