// Convolution as GEMM over im2col rows. Forward: out[M x out_c] = cols[M x patch] * W^T with the
// bias/ReLU epilogue fused. Backward data: dcols = dY * W, then col2im. Backward filter:
// dW = dY^T * cols (trans_a, k = M), d bias = column sums of dY.
// Scratch layout for each pass: [im2col or dcols, 64-byte aligned][the GEMM's scratch].
#include "kernels/conv2d.h"

#include <cstdint>

#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "kernels/im2col.h"
#include "kernels/kernel_path.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

size_t align64(size_t bytes) {
  return (bytes + 63) & ~size_t{63};
}

int rows_of(const Conv2dShape& s) {
  return s.batch * s.out_h() * s.out_w();
}

size_t col_bytes(const Conv2dShape& s) {
  return align64(static_cast<size_t>(rows_of(s)) * static_cast<size_t>(s.patch()) * sizeof(float));
}

// A 1x1 stride-1 unpadded convolution reads its input as the im2col matrix itself.
bool input_is_cols(const Conv2dShape& s) {
  return s.kernel_h == 1 && s.kernel_w == 1 && s.stride == 1 && s.pad == 0;
}

GemmShape forward_gemm(const Conv2dShape& s) {
  GemmShape g;
  g.m = rows_of(s);
  g.n = s.out_c;
  g.k = s.patch();
  g.trans_b = true;  // weights are [out_c][patch]
  g.lda = g.k;
  g.ldb = g.k;
  g.ldc = g.n;
  return g;
}

GemmShape backward_data_gemm(const Conv2dShape& s) {
  GemmShape g;
  g.m = rows_of(s);
  g.n = s.patch();
  g.k = s.out_c;
  g.lda = g.k;
  g.ldb = g.n;
  g.ldc = g.n;
  return g;
}

GemmShape backward_filter_gemm(const Conv2dShape& s) {
  GemmShape g;
  g.m = s.out_c;
  g.n = s.patch();
  g.k = rows_of(s);
  g.trans_a = true;  // grad_output is [M][out_c]
  g.lda = s.out_c;
  g.ldb = g.n;
  g.ldc = g.n;
  return g;
}

// Carves [cols][gemm scratch] out of the caller's buffer, or says how much is missing.
Status carve(const char* what, const Conv2dShape& s, bool need_cols, size_t gemm_bytes,
             void* scratch, size_t scratch_bytes, float** cols, void** gemm_scratch,
             size_t* gemm_scratch_bytes) {
  const size_t cols_size = need_cols ? col_bytes(s) : 0;
  const size_t need = cols_size + gemm_bytes + (cols_size != 0 ? 64 : 0);
  if (need == 0) {
    *cols = nullptr;
    *gemm_scratch = nullptr;
    *gemm_scratch_bytes = 0;
    return Status::Ok();
  }
  if (scratch == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: scratch is null, need %s B", what,
                         grouped(need).text);
  }
  if (scratch_bytes < need) {
    return Status::Error(StatusCode::kOutOfMemory, "%s: scratch has %s B, need %s B", what,
                         grouped(scratch_bytes).text, grouped(need).text);
  }
  unsigned char* base = static_cast<unsigned char*>(scratch);
  size_t left = scratch_bytes;
  if (cols_size != 0) {
    const uintptr_t raw = reinterpret_cast<uintptr_t>(base);
    const size_t pad = ((raw + 63) & ~uintptr_t{63}) - raw;
    *cols = reinterpret_cast<float*>(base + pad);
    base += pad + cols_size;
    left -= pad + cols_size;
  } else {
    *cols = nullptr;
  }
  *gemm_scratch = gemm_bytes != 0 ? base : nullptr;
  *gemm_scratch_bytes = gemm_bytes != 0 ? left : 0;
  return Status::Ok();
}

Status check_pointers(const char* what, const void* x, const char* x_name, const void* y,
                      const char* y_name, const void* z, const char* z_name) {
  if (x == nullptr || y == nullptr || z == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: null pointer (%s=%s %s=%s %s=%s)", what,
                         x_name, x ? "set" : "null", y_name, y ? "set" : "null", z_name,
                         z ? "set" : "null");
  }
  return Status::Ok();
}

struct Im2colJob {
  const Conv2dShape* shape;
  const float* input;
  float* cols;
  int rows;
};

void run_im2col(void* context, int worker, int workers) {
  const Im2colJob& job = *static_cast<const Im2colJob*>(context);
  const int begin = static_cast<int>(static_cast<int64_t>(job.rows) * worker / workers);
  const int end = static_cast<int>(static_cast<int64_t>(job.rows) * (worker + 1) / workers);
  internal::f32_im2col(*job.shape, job.input, begin, end,
                       job.cols + static_cast<ptrdiff_t>(begin) * job.shape->patch());
}

void im2col_all(const Conv2dShape& s, const float* input, float* cols) {
  Im2colJob job{&s, input, cols, rows_of(s)};
  parallel_run(parallel_runner(), run_im2col, &job);
}

struct Col2imJob {
  const Conv2dShape* shape;
  const float* cols;
  float* grad_input;
};

void run_col2im(void* context, int worker, int workers) {
  const Col2imJob& job = *static_cast<const Col2imJob*>(context);
  const int batch = job.shape->batch;
  const int begin = static_cast<int>(static_cast<int64_t>(batch) * worker / workers);
  const int end = static_cast<int>(static_cast<int64_t>(batch) * (worker + 1) / workers);
  internal::f32_col2im(*job.shape, job.cols, begin, end, job.grad_input);
}

}  // namespace

Status conv2d_validate(const Conv2dShape& s) {
  if (s.batch <= 0 || s.in_h <= 0 || s.in_w <= 0 || s.in_c <= 0 || s.out_c <= 0 ||
      s.kernel_h <= 0 || s.kernel_w <= 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d: sizes must be positive (batch=%d in=%dx%dx%d out_c=%d "
                         "kernel=%dx%d)",
                         s.batch, s.in_h, s.in_w, s.in_c, s.out_c, s.kernel_h, s.kernel_w);
  }
  if (s.stride <= 0 || s.pad < 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d: stride must be positive and pad not negative (stride=%d pad=%d)",
                         s.stride, s.pad);
  }
  // Sizes go through int64 so that a huge shape is an error, not an overflow.
  const int64_t padded_h = int64_t{s.in_h} + 2 * int64_t{s.pad};
  const int64_t padded_w = int64_t{s.in_w} + 2 * int64_t{s.pad};
  if (padded_h < s.kernel_h || padded_w < s.kernel_w) {
    return Status::Error(
        StatusCode::kInvalidArgument, "conv2d: kernel %dx%d larger than padded input %lldx%lld",
        s.kernel_h, s.kernel_w, static_cast<long long>(padded_h), static_cast<long long>(padded_w));
  }
  if (s.pad >= s.kernel_h || s.pad >= s.kernel_w) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d: pad=%d must be smaller than the kernel %dx%d", s.pad, s.kernel_h,
                         s.kernel_w);
  }
  const int64_t oh = (padded_h - s.kernel_h) / s.stride + 1;
  const int64_t ow = (padded_w - s.kernel_w) / s.stride + 1;
  const int64_t rows = int64_t{s.batch} * oh * ow;
  const int64_t patch = int64_t{s.kernel_h} * s.kernel_w * s.in_c;
  const int64_t input = int64_t{s.batch} * s.in_h * s.in_w * s.in_c;
  constexpr int64_t kIntMax = 0x7fffffff;
  if (rows > kIntMax || patch > kIntMax || input > kIntMax || rows * patch > kIntMax * 16 ||
      rows * s.out_c > kIntMax) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d: shape too large (%lld output rows, patch %lld)",
                         static_cast<long long>(rows), static_cast<long long>(patch));
  }
  return Status::Ok();
}

size_t f32_conv2d_forward_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  const size_t cols = input_is_cols(s) ? 0 : col_bytes(s) + 64;
  return cols + f32_gemm_scratch_bytes(forward_gemm(s));
}

Status f32_conv2d_forward(const Conv2dShape& s, const float* input, const float* weights,
                          const float* bias, bool relu, float* output, void* scratch,
                          size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(
      check_pointers("conv2d forward", input, "input", weights, "weights", output, "output"));
  const GemmShape g = forward_gemm(s);
  float* cols = nullptr;
  void* gemm_scratch = nullptr;
  size_t gemm_bytes = 0;
  RLS_RETURN_IF_ERROR(carve("conv2d forward", s, !input_is_cols(s), f32_gemm_scratch_bytes(g),
                            scratch, scratch_bytes, &cols, &gemm_scratch, &gemm_bytes));
  const float* a = input;
  if (cols != nullptr) {
    im2col_all(s, input, cols);
    a = cols;
  }
  GemmEpilogue epilogue;
  epilogue.bias = bias;
  epilogue.relu = relu;
  return f32_gemm(g, a, weights, output, epilogue, gemm_scratch, gemm_bytes);
}

size_t f32_conv2d_backward_data_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  return col_bytes(s) + 64 + f32_gemm_scratch_bytes(backward_data_gemm(s));
}

Status f32_conv2d_backward_data(const Conv2dShape& s, const float* grad_output,
                                const float* weights, float* grad_input, void* scratch,
                                size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(check_pointers("conv2d backward data", grad_output, "grad_output", weights,
                                     "weights", grad_input, "grad_input"));
  const GemmShape g = backward_data_gemm(s);
  float* cols = nullptr;
  void* gemm_scratch = nullptr;
  size_t gemm_bytes = 0;
  RLS_RETURN_IF_ERROR(carve("conv2d backward data", s, true, f32_gemm_scratch_bytes(g), scratch,
                            scratch_bytes, &cols, &gemm_scratch, &gemm_bytes));
  RLS_RETURN_IF_ERROR(
      f32_gemm(g, grad_output, weights, cols, GemmEpilogue{}, gemm_scratch, gemm_bytes));
  Col2imJob job{&s, cols, grad_input};
  parallel_run(parallel_runner(), run_col2im, &job);
  return Status::Ok();
}

size_t f32_conv2d_backward_filter_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  const size_t cols = input_is_cols(s) ? 0 : col_bytes(s) + 64;
  return cols + f32_gemm_scratch_bytes(backward_filter_gemm(s));
}

Status f32_conv2d_backward_filter(const Conv2dShape& s, const float* input,
                                  const float* grad_output, float* grad_weights, float* grad_bias,
                                  void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(check_pointers("conv2d backward filter", input, "input", grad_output,
                                     "grad_output", grad_weights, "grad_weights"));
  const GemmShape g = backward_filter_gemm(s);
  float* cols = nullptr;
  void* gemm_scratch = nullptr;
  size_t gemm_bytes = 0;
  RLS_RETURN_IF_ERROR(carve("conv2d backward filter", s, !input_is_cols(s),
                            f32_gemm_scratch_bytes(g), scratch, scratch_bytes, &cols, &gemm_scratch,
                            &gemm_bytes));
  const float* b = input;
  if (cols != nullptr) {
    im2col_all(s, input, cols);
    b = cols;
  }
  RLS_RETURN_IF_ERROR(
      f32_gemm(g, grad_output, b, grad_weights, GemmEpilogue{}, gemm_scratch, gemm_bytes));
  if (grad_bias != nullptr) {
    RLS_RETURN_IF_ERROR(f32_column_sum(rows_of(s), s.out_c, grad_output, grad_bias));
  }
  return Status::Ok();
}

}  // namespace rls::kernels
