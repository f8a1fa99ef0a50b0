// Convolution as GEMM over im2col rows, in chunks that stay in the worker's L2:
//  forward:         out[M x out_c] = cols[M x patch] * W^T, bias/ReLU fused in the epilogue;
//                   rows split over workers, each worker builds and multiplies its own chunks.
//  backward data:   dcols = dY * W per chunk, then col2im adds the chunk into grad_input;
//                   images split over workers (col2im of one image never races another).
//  backward filter: dW^T = sum over row chunks of cols_chunk^T * dY_chunk (trans_a), then one
//                   transpose into dW. This way round the big operand (im2col) is read in place
//                   and only dY is packed; the other way, packing im2col cost a quarter of the
//                   compute at out_c = 32. The patch positions (rows of dW^T) are split over
//                   workers, each building only its columns of im2col. d bias = column sums of dY.
// Every element is computed by the same operations whatever the worker count: rows are
// independent in the first two passes, and the row chunks of the third depend on the shape only.
// Scratch: per worker [chunk buffer, 64-byte aligned][that chunk's GEMM scratch].
// The forward and backward filter tasks also serve conv2d_cols.cc, where im2col is a caller's
// full buffer (ConvJob::keep_cols, from_cols) instead of the chunk buffer: the same chunks, splits
// and GEMMs.
#include "kernels/conv2d.h"

#include <cstdint>

#include "kernels/conv2d_internal.h"
#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"
#include "kernels/im2col.h"
#include "kernels/kernel_path.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace internal {
namespace {

// [begin, end) of `units` for worker w of n.
void share(int units, int worker, int workers, int* begin, int* end) {
  *begin = static_cast<int>(static_cast<int64_t>(units) * worker / workers);
  *end = static_cast<int>(static_cast<int64_t>(units) * (worker + 1) / workers);
}

}  // namespace

void ConvJob::run_gemm(int worker, const GemmShape& g, const float* a, const float* b, float* c,
                       const GemmEpilogue& e) {
  // Cannot fail after the checks in the entry points; kept as a flag, not a crash.
  Status status = f32_gemm_serial(g, a, b, c, e, gemm_scratch(worker), plan.gemm_bytes);
  if (!status.ok() && !failed.exchange(true, std::memory_order_acq_rel)) failure = status;
}

void conv2d_forward_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  const int rows = conv2d_rows(s);
  int begin, end;
  share((rows + kConvRowUnit - 1) / kConvRowUnit, worker, job.plan.workers, &begin, &end);
  begin *= kConvRowUnit;
  end = end * kConvRowUnit < rows ? end * kConvRowUnit : rows;
  GemmEpilogue e;
  e.bias = job.bias;
  e.relu = job.relu;
  for (int r0 = begin; r0 < end; r0 += job.plan.chunk) {
    const int r1 = r0 + job.plan.chunk < end ? r0 + job.plan.chunk : end;
    // The chunk's rows laid out as in the chunk buffer (patch() floats each), so the GEMM reads
    // the same matrix either way.
    float* cols = job.keep_cols != nullptr ? job.keep_cols + static_cast<ptrdiff_t>(r0) * s.patch()
                                           : job.chunk_buffer(worker);
    f32_im2col(s, job.input, r0, r1, 0, s.patch(), cols, s.patch());
    job.run_gemm(worker, conv2d_forward_gemm(s, r1 - r0), cols, job.weights,
                 job.out + static_cast<ptrdiff_t>(r0) * s.out_c, e);
  }
}

void conv2d_backward_data_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  int b0, b1;
  share(s.batch, worker, job.plan.workers, &b0, &b1);
  if (b0 >= b1) return;
  const ptrdiff_t image = static_cast<ptrdiff_t>(s.in_h) * s.in_w * s.in_c;
  float* grad_input = job.out;
  for (ptrdiff_t i = b0 * image; i < b1 * image; ++i)
    grad_input[i] = 0.0f;
  const int per_image = s.out_h() * s.out_w();
  const int end = b1 * per_image;
  float* dcols = job.chunk_buffer(worker);
  for (int r0 = b0 * per_image; r0 < end; r0 += job.plan.chunk) {
    const int r1 = r0 + job.plan.chunk < end ? r0 + job.plan.chunk : end;
    job.run_gemm(worker, conv2d_backward_data_gemm(s, r1 - r0),
                 job.grad_output + static_cast<ptrdiff_t>(r0) * s.out_c, job.weights, dcols,
                 GemmEpilogue{});
    f32_col2im_add(s, dcols, r0, r1, grad_input);
  }
}

void conv2d_backward_filter_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  const int c0 = job.plan.cols_per_worker * worker;
  if (c0 >= s.patch()) return;
  const int c1 =
      c0 + job.plan.cols_per_worker < s.patch() ? c0 + job.plan.cols_per_worker : s.patch();
  const int rows = conv2d_rows(s);
  unsigned char* own = reinterpret_cast<unsigned char*>(job.chunk_buffer(worker));
  float* transposed = reinterpret_cast<float*>(own + job.plan.transposed_offset);
  for (int r0 = 0; r0 < rows; r0 += job.plan.chunk) {
    const int r1 = r0 + job.plan.chunk < rows ? r0 + job.plan.chunk : rows;
    const float* cols;
    int lda;
    if (job.from_cols != nullptr) {
      // The forward's im2col, read in place: the worker's columns of rows [r0, r1).
      cols = job.from_cols + static_cast<ptrdiff_t>(r0) * s.patch() + c0;
      lda = s.patch();
    } else {
      float* chunk = reinterpret_cast<float*>(own);
      f32_im2col(s, job.input, r0, r1, c0, c1, chunk, c1 - c0);
      cols = chunk;
      lda = c1 - c0;
    }
    GemmShape g = conv2d_backward_filter_gemm(s, r1 - r0, c1 - c0, lda);
    g.beta = r0 == 0 ? 0.0f : 1.0f;  // the first chunk overwrites, the others accumulate
    job.run_gemm(worker, g, cols, job.grad_output + static_cast<ptrdiff_t>(r0) * s.out_c,
                 transposed, GemmEpilogue{});
  }
  for (int oc = 0; oc < s.out_c; ++oc) {
    float* dst = job.out + static_cast<ptrdiff_t>(oc) * s.patch();
    for (int j = c0; j < c1; ++j) {
      dst[j] = transposed[static_cast<ptrdiff_t>(j - c0) * s.out_c + oc];
    }
  }
}

Status conv2d_run(ConvJob& job, ParallelTask task) {
  if (job.plan.workers <= 1) {
    task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), task, &job);
  }
  if (job.failed.load(std::memory_order_acquire)) {
    return Status::Error(job.failure.code(), "conv2d: a chunk GEMM failed: %s",
                         job.failure.message());
  }
  return Status::Ok();
}

}  // namespace internal

Status f32_conv2d_forward(const Conv2dShape& s, const float* input, const float* weights,
                          const float* bias, bool relu, float* output, void* scratch,
                          size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d forward", input, "input", weights,
                                                      "weights", output, "output"));
  GemmEpilogue e;
  e.bias = bias;
  e.relu = relu;
  if (internal::conv2d_input_is_cols(s)) {
    return f32_gemm(internal::conv2d_forward_gemm(s, internal::conv2d_rows(s)), input, weights,
                    output, e, scratch, scratch_bytes);
  }
  internal::ConvJob job;
  RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d forward", s, internal::conv2d_forward_plan,
                                                scratch, scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.input = input;
  job.weights = weights;
  job.bias = bias;
  job.relu = relu;
  job.out = output;
  return internal::conv2d_run(job, internal::conv2d_forward_task);
}

Status f32_conv2d_backward_data(const Conv2dShape& s, const float* grad_output,
                                const float* weights, float* grad_input, void* scratch,
                                size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d backward data", grad_output,
                                                      "grad_output", weights, "weights", grad_input,
                                                      "grad_input"));
  if (internal::conv2d_input_is_cols(s)) {
    return f32_gemm(internal::conv2d_backward_data_gemm(s, internal::conv2d_rows(s)), grad_output,
                    weights, grad_input, GemmEpilogue{}, scratch, scratch_bytes);
  }
  internal::ConvJob job;
  RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d backward data", s,
                                                internal::conv2d_backward_data_plan, scratch,
                                                scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.grad_output = grad_output;
  job.weights = weights;
  job.out = grad_input;
  return internal::conv2d_run(job, internal::conv2d_backward_data_task);
}

Status f32_conv2d_backward_filter(const Conv2dShape& s, const float* input,
                                  const float* grad_output, float* grad_weights, float* grad_bias,
                                  void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d backward filter", input, "input",
                                                      grad_output, "grad_output", grad_weights,
                                                      "grad_weights"));
  if (internal::conv2d_input_is_cols(s)) {
    RLS_RETURN_IF_ERROR(f32_gemm(internal::conv2d_pointwise_backward_filter(s), grad_output, input,
                                 grad_weights, GemmEpilogue{}, scratch, scratch_bytes));
  } else {
    internal::ConvJob job;
    RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d backward filter", s,
                                                  internal::conv2d_backward_filter_plan, scratch,
                                                  scratch_bytes, &job.plan, &job.scratch));
    job.shape = &s;
    job.input = input;
    job.grad_output = grad_output;
    job.out = grad_weights;
    RLS_RETURN_IF_ERROR(internal::conv2d_run(job, internal::conv2d_backward_filter_task));
  }
  if (grad_bias != nullptr) {
    RLS_RETURN_IF_ERROR(f32_column_sum(internal::conv2d_rows(s), s.out_c, grad_output, grad_bias));
  }
  return Status::Ok();
}

}  // namespace rls::kernels
