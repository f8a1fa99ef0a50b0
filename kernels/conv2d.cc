// Convolution as GEMM over im2col rows, in chunks that stay in the worker's L2:
//  forward:         out[M x out_c] = cols[M x patch] * W^T, bias/ReLU fused in the epilogue;
//                   a worker builds and multiplies one chunk of rows at a time.
//  backward data:   dcols = dY * W per chunk, then col2im adds the chunk into grad_input; a
//                   worker takes whole images at a time (col2im of one image never races
//                   another's).
//  backward filter: dW^T = sum over row chunks of cols_chunk^T * dY_chunk (trans_a), then one
//                   transpose into dW. This way round the big operand (im2col) is read in place
//                   and only dY is packed; the other way, packing im2col measured a sizeable
//                   part of the compute at out_c = 32. The chunks are summed in
//                   kConvFilterGroups fixed groups, a group at a time, and the groups' partial
//                   sums added in order while transposing. (Splitting the patch positions over
//                   workers instead made each worker pack all of dY, and conv1 gained little
//                   from a second worker: BENCHMARKS.md.) d bias = column sums of dY.
// Each worker starts on its equal share of those rows, images and groups, and a worker that runs
// out takes over what another has not reached (StealingQueue): on a busy host a slowed worker
// holds up the others less.
// Every element is computed by the same operations whatever the worker count: rows are
// independent in the first two passes, and the chunks and groups of the third depend on the
// shape only.
// The forward and backward filter passes also read uint8 planes (the _u8 entry points): only the
// chunk's im2col differs, converting each element as it is gathered (f32_im2col_u8).
// Scratch: per worker [chunk buffer, 64-byte aligned][that chunk's GEMM scratch]; then, for the
// backward filter pass, the groups' partial sums.
#include "kernels/conv2d.h"

#include <cstdint>

#include "kernels/conv2d_internal.h"
#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"
#include "kernels/im2col.h"
#include "kernels/kernel_path.h"
#include "kernels/work_share.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace internal {
void ConvJob::run_gemm(int worker, const GemmShape& g, const float* a, const float* b, float* c,
                       const GemmEpilogue& e) {
  // Cannot fail after the checks in the entry points; kept as a flag, not a crash.
  Status status = f32_gemm_serial(g, a, b, c, e, gemm_scratch(worker), plan.gemm_bytes);
  if (!status.ok() && !failed.exchange(true, std::memory_order_acq_rel)) failure = status;
}

void ConvJob::im2col(int r0, int r1, float* cols) const {
  const Conv2dShape& s = *shape;
  if (u8_input.planes != nullptr) {
    f32_im2col_u8(s, u8_input, r0, r1, 0, s.patch(), cols, s.patch());
  } else {
    f32_im2col(s, input, r0, r1, 0, s.patch(), cols, s.patch());
  }
}

void conv2d_forward_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  const int rows = conv2d_rows(s);
  GemmEpilogue e;
  e.bias = job.bias;
  e.relu = job.relu;
  int u0 = 0, u1 = 0;
  while (job.queue->take(worker, job.plan.run, &u0, &u1)) {
    const int r0 = u0 * kConvRowUnit;
    const int r1 = u1 * kConvRowUnit < rows ? u1 * kConvRowUnit : rows;
    float* cols = job.chunk_buffer(worker);
    job.im2col(r0, r1, cols);
    job.run_gemm(worker, conv2d_forward_gemm(s, r1 - r0), cols, job.weights,
                 job.out + static_cast<ptrdiff_t>(r0) * s.out_c, e);
  }
}

void conv2d_backward_data_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  const ptrdiff_t image = static_cast<ptrdiff_t>(s.in_h) * s.in_w * s.in_c;
  const int per_image = s.out_h() * s.out_w();
  float* grad_input = job.out;
  float* dcols = job.chunk_buffer(worker);
  int b0 = 0, b1 = 0;
  while (job.queue->take(worker, job.plan.run, &b0, &b1)) {
    for (ptrdiff_t i = b0 * image; i < b1 * image; ++i)
      grad_input[i] = 0.0f;
    const int end = b1 * per_image;
    for (int r0 = b0 * per_image; r0 < end; r0 += job.plan.chunk) {
      const int r1 = r0 + job.plan.chunk < end ? r0 + job.plan.chunk : end;
      job.run_gemm(worker, conv2d_backward_data_gemm(s, r1 - r0),
                   job.grad_output + static_cast<ptrdiff_t>(r0) * s.out_c, job.weights, dcols,
                   GemmEpilogue{});
      f32_col2im_add(s, dcols, r0, r1, grad_input);
    }
  }
}

namespace {

// Group g's partial dW^T: its chunks of rows in order, the first overwriting.
void backward_filter_group(ConvJob& job, int worker, int group) {
  const Conv2dShape& s = *job.shape;
  const int rows = conv2d_rows(s);
  const int chunks = (rows + job.plan.chunk - 1) / job.plan.chunk;
  const Share<int> own = equal_share(chunks, group, job.plan.groups);
  const int c0 = own.begin, c1 = own.end;
  float* partial = job.partial(group);
  for (int c = c0; c < c1; ++c) {
    const int r0 = c * job.plan.chunk;
    const int r1 = r0 + job.plan.chunk < rows ? r0 + job.plan.chunk : rows;
    float* cols = job.chunk_buffer(worker);
    job.im2col(r0, r1, cols);
    GemmShape g = conv2d_backward_filter_gemm(s, r1 - r0);
    g.beta = c == c0 ? 0.0f : 1.0f;
    job.run_gemm(worker, g, cols, job.grad_output + static_cast<ptrdiff_t>(r0) * s.out_c, partial,
                 GemmEpilogue{});
  }
}

void backward_filter_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  if (worker >= job.plan.workers) return;
  int group = 0, next = 0;
  while (job.queue->take(worker, 1, &group, &next))
    backward_filter_group(job, worker, group);
}

// dW[oc][j] = the groups' dW^T[j][oc] summed in group order; output channels split over workers.
void combine_task(void* context, int worker, int workers) {
  const ConvJob& job = *static_cast<const ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  const Share<int> channels = equal_share(s.out_c, worker, workers);
  for (int oc = channels.begin; oc < channels.end; ++oc) {
    float* dst = job.out + static_cast<ptrdiff_t>(oc) * s.patch();
    const float* first = job.partial(0) + oc;
    for (int j = 0; j < s.patch(); ++j)
      dst[j] = first[static_cast<ptrdiff_t>(j) * s.out_c];
    for (int group = 1; group < job.plan.groups; ++group) {
      const float* part = job.partial(group) + oc;
      for (int j = 0; j < s.patch(); ++j)
        dst[j] += part[static_cast<ptrdiff_t>(j) * s.out_c];
    }
  }
}

}  // namespace

Status conv2d_run_backward_filter(ConvJob& job) {
  RLS_RETURN_IF_ERROR(conv2d_run(job, backward_filter_task));
  if (job.plan.workers <= 1) {
    combine_task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), combine_task, &job);
  }
  return Status::Ok();
}

Status conv2d_run(ConvJob& job, ParallelTask task) {
  StealingQueue queue(job.plan.units, job.plan.workers);
  job.queue = &queue;
  if (job.plan.workers <= 1) {
    task(&job, 0, 1);
  } else {
    parallel_run_shared(parallel_runner(), task, &job);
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

namespace {

// Every plane of a U8Planes input is there.
Status check_planes(const char* what, const Conv2dShape& s, const U8Planes& input) {
  const int planes = s.batch * s.in_c;  // within int: conv2d_validate bounds the input's size
  for (int i = 0; i < planes; ++i) {
    if (input.planes[i] == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "%s: input plane %d of %d is null", what,
                           i, planes);
    }
  }
  return Status::Ok();
}

}  // namespace

Status f32_conv2d_forward_u8(const Conv2dShape& s, const U8Planes& input, const float* weights,
                             const float* bias, bool relu, float* output, void* scratch,
                             size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d forward u8", input.planes, "input",
                                                      weights, "weights", output, "output"));
  RLS_RETURN_IF_ERROR(check_planes("conv2d forward u8", s, input));
  internal::ConvJob job;
  RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d forward u8", s,
                                                internal::conv2d_forward_plan, scratch,
                                                scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.u8_input = input;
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
    RLS_RETURN_IF_ERROR(internal::conv2d_run_backward_filter(job));
  }
  if (grad_bias != nullptr) {
    RLS_RETURN_IF_ERROR(f32_column_sum(internal::conv2d_rows(s), s.out_c, grad_output, grad_bias));
  }
  return Status::Ok();
}

Status f32_conv2d_backward_filter_u8(const Conv2dShape& s, const U8Planes& input,
                                     const float* grad_output, float* grad_weights,
                                     float* grad_bias, void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d backward filter u8", input.planes,
                                                      "input", grad_output, "grad_output",
                                                      grad_weights, "grad_weights"));
  RLS_RETURN_IF_ERROR(check_planes("conv2d backward filter u8", s, input));
  internal::ConvJob job;
  RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d backward filter u8", s,
                                                internal::conv2d_backward_filter_plan, scratch,
                                                scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.u8_input = input;
  job.grad_output = grad_output;
  job.out = grad_weights;
  RLS_RETURN_IF_ERROR(internal::conv2d_run_backward_filter(job));
  if (grad_bias != nullptr) {
    RLS_RETURN_IF_ERROR(f32_column_sum(internal::conv2d_rows(s), s.out_c, grad_output, grad_bias));
  }
  return Status::Ok();
}

}  // namespace rls::kernels
