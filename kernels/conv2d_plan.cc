// How each conv2d pass divides its work and its scratch: the GEMM shapes, the row chunks, the
// split over workers, the scratch queries, and the argument checks every entry point starts with.
// The chunk sizes depend on the shape only (they decide the summation order of dW), never on the
// worker count.
#include <cstdint>

#include "kernels/conv2d.h"
#include "kernels/conv2d_internal.h"
#include "kernels/kernel_path.h"
#include "kernels/scratch_check.h"

namespace rls::kernels {
namespace internal {
namespace {

size_t align64(size_t bytes) {
  return (bytes + 63) & ~size_t{63};
}

// Rows per chunk when a chunk row holds `width` floats.
int chunk_rows(int width, int rows) {
  int r = static_cast<int>(kConvChunkBytes / (static_cast<size_t>(width) * sizeof(float)));
  r = r < kConvRowUnit ? kConvRowUnit : r / kConvRowUnit * kConvRowUnit;
  return r < rows ? r : rows;
}

int cap_workers(int workers, int units) {
  if (workers > units) workers = units;
  return workers < 1 ? 1 : workers;
}

}  // namespace

ConvPlan conv2d_forward_plan(const Conv2dShape& s, int workers) {
  ConvPlan p;
  const int rows = conv2d_rows(s);
  p.units = (rows + kConvRowUnit - 1) / kConvRowUnit;
  p.workers = cap_workers(workers, p.units);
  p.chunk = chunk_rows(s.patch(), rows);
  p.run = (p.chunk + kConvRowUnit - 1) / kConvRowUnit;
  p.chunk_bytes = align64(static_cast<size_t>(p.chunk) * s.patch() * sizeof(float));
  p.gemm_bytes = f32_gemm_serial_scratch_bytes(conv2d_forward_gemm(s, p.chunk));
  return p;
}

ConvPlan conv2d_backward_filter_plan(const Conv2dShape& s, int workers) {
  ConvPlan p;
  const int rows = conv2d_rows(s);
  // The chunk and the groups depend on the shape only (they decide the summation order of dW).
  p.chunk = chunk_rows(s.patch(), rows);
  const int chunks = (rows + p.chunk - 1) / p.chunk;
  p.groups = chunks < kConvFilterGroups ? chunks : kConvFilterGroups;
  p.units = p.groups;
  p.run = 1;
  p.workers = cap_workers(workers, p.groups);
  p.chunk_bytes = align64(static_cast<size_t>(p.chunk) * s.patch() * sizeof(float));
  p.partial_bytes = align64(static_cast<size_t>(s.patch()) * s.out_c * sizeof(float));
  p.gemm_bytes = f32_gemm_serial_scratch_bytes(conv2d_backward_filter_gemm(s, p.chunk));
  return p;
}

int conv2d_runner_workers() {
  ParallelRunner* runner = parallel_runner();
  return runner == nullptr ? 1 : runner->worker_count();
}

GemmShape conv2d_forward_gemm(const Conv2dShape& s, int rows) {
  return GemmShape::nt(rows, s.out_c, s.patch());  // weights are [out_c][patch]
}

GemmShape conv2d_backward_data_gemm(const Conv2dShape& s, int rows) {
  return GemmShape::nn(rows, s.patch(), s.out_c);
}

// Rows [c0, c0 + cols) of dW^T over `rows` rows of im2col and dY.
GemmShape conv2d_backward_filter_gemm(const Conv2dShape& s, int rows) {
  return GemmShape::tn(s.patch(), s.out_c, rows);
}

GemmShape conv2d_pointwise_backward_filter(const Conv2dShape& s) {
  return GemmShape::tn(s.out_c, s.patch(), conv2d_rows(s));  // grad_output is [M][out_c]
}

ConvPlan conv2d_backward_data_plan(const Conv2dShape& s, int workers) {
  ConvPlan p;
  p.units = s.batch;
  p.workers = cap_workers(workers, s.batch);
  p.chunk = chunk_rows(s.patch(), conv2d_rows(s));
  const int per_image = s.out_h() * s.out_w();
  p.run = p.chunk / per_image < 1 ? 1 : p.chunk / per_image;
  p.chunk_bytes = align64(static_cast<size_t>(p.chunk) * s.patch() * sizeof(float));
  p.gemm_bytes = f32_gemm_serial_scratch_bytes(conv2d_backward_data_gemm(s, p.chunk));
  return p;
}

Status conv2d_fit_plan(const char* what, const Conv2dShape& s, ConvPlanMaker make, void* scratch,
                       size_t scratch_bytes, ConvPlan* plan, unsigned char** base) {
  *plan = make(s, conv2d_runner_workers());
  const size_t one_worker = make(s, 1).total_bytes();
  // kernels/scratch_check.h's rule; a scratch too small for every worker runs on fewer.
  if (scratch == nullptr) return scratch_null_error(what, one_worker);
  while (plan->workers > 1 && plan->total_bytes() > scratch_bytes) {
    *plan = make(s, plan->workers - 1);
  }
  if (plan->total_bytes() > scratch_bytes) {
    return scratch_short_error(what, scratch_bytes, one_worker);
  }
  const uintptr_t raw = reinterpret_cast<uintptr_t>(scratch);
  *base = static_cast<unsigned char*>(scratch) + (((raw + 63) & ~uintptr_t{63}) - raw);
  return Status::Ok();
}

Status conv2d_check_pointers(const char* what, const void* x, const char* x_name, const void* y,
                             const char* y_name, const void* z, const char* z_name) {
  if (x == nullptr || y == nullptr || z == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: null pointer (%s=%s %s=%s %s=%s)", what,
                         x_name, x ? "set" : "null", y_name, y ? "set" : "null", z_name,
                         z ? "set" : "null");
  }
  return Status::Ok();
}

}  // namespace internal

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
      rows * s.out_c > kIntMax || patch * s.out_c > kIntMax) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d: shape too large (%lld output rows, patch %lld)",
                         static_cast<long long>(rows), static_cast<long long>(patch));
  }
  return Status::Ok();
}

size_t f32_conv2d_forward_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  if (internal::conv2d_input_is_cols(s)) {
    return f32_gemm_scratch_bytes(internal::conv2d_forward_gemm(s, internal::conv2d_rows(s)));
  }
  return internal::conv2d_forward_plan(s, internal::conv2d_runner_workers()).total_bytes();
}

size_t f32_conv2d_backward_data_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  if (internal::conv2d_input_is_cols(s)) {
    return f32_gemm_scratch_bytes(internal::conv2d_backward_data_gemm(s, internal::conv2d_rows(s)));
  }
  return internal::conv2d_backward_data_plan(s, internal::conv2d_runner_workers()).total_bytes();
}

size_t f32_conv2d_backward_filter_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  if (internal::conv2d_input_is_cols(s)) {
    return f32_gemm_scratch_bytes(internal::conv2d_pointwise_backward_filter(s));
  }
  return internal::conv2d_backward_filter_plan(s, internal::conv2d_runner_workers()).total_bytes();
}

// The u8 passes always build im2col rows, 1x1 convolutions too.
size_t f32_conv2d_forward_u8_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  return internal::conv2d_forward_plan(s, internal::conv2d_runner_workers()).total_bytes();
}

size_t f32_conv2d_backward_filter_u8_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  return internal::conv2d_backward_filter_plan(s, internal::conv2d_runner_workers()).total_bytes();
}

}  // namespace rls::kernels
