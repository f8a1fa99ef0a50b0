// The training pair of conv2d entry points: a forward pass that leaves its whole im2col in a
// caller's buffer, and a backward filter pass that reads it there instead of building it again.
// Building im2col costs as much as conv1's weight-gradient GEMM; keeping it costs its size
// (rows x patch floats). Both run conv2d.cc's tasks on the plans of conv2d_plan.cc minus the chunk
// buffer, so the chunks, the worker splits and the GEMM shapes are those of f32_conv2d_forward and
// f32_conv2d_backward_filter: the results are theirs, bit for bit.
#include <cstdint>

#include "kernels/conv2d.h"
#include "kernels/conv2d_internal.h"
#include "kernels/elementwise.h"

namespace rls::kernels {

Status f32_conv2d_forward_keep_cols(const Conv2dShape& s, const float* input, const float* weights,
                                    const float* bias, bool relu, float* output, float* cols,
                                    void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  if (internal::conv2d_input_is_cols(s)) {
    // The input is its own im2col: nothing to keep.
    return f32_conv2d_forward(s, input, weights, bias, relu, output, scratch, scratch_bytes);
  }
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d forward", input, "input", weights,
                                                      "weights", output, "output"));
  if (cols == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d forward keep cols: cols is null, need %s floats",
                         grouped(f32_conv2d_cols_floats(s)).text);
  }
  internal::ConvJob job;
  RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d forward keep cols", s,
                                                internal::conv2d_forward_keep_cols_plan, scratch,
                                                scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.input = input;
  job.weights = weights;
  job.bias = bias;
  job.relu = relu;
  job.out = output;
  job.keep_cols = cols;
  return internal::conv2d_run(job, internal::conv2d_forward_task);
}

Status f32_conv2d_backward_filter_from_cols(const Conv2dShape& s, const float* cols,
                                            const float* grad_output, float* grad_weights,
                                            float* grad_bias, void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  if (internal::conv2d_input_is_cols(s)) {
    // `cols` is the input here.
    return f32_conv2d_backward_filter(s, cols, grad_output, grad_weights, grad_bias, scratch,
                                      scratch_bytes);
  }
  RLS_RETURN_IF_ERROR(internal::conv2d_check_pointers("conv2d backward filter from cols", cols,
                                                      "cols", grad_output, "grad_output",
                                                      grad_weights, "grad_weights"));
  internal::ConvJob job;
  RLS_RETURN_IF_ERROR(internal::conv2d_fit_plan("conv2d backward filter from cols", s,
                                                internal::conv2d_backward_filter_from_cols_plan,
                                                scratch, scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.grad_output = grad_output;
  job.out = grad_weights;
  job.from_cols = cols;
  RLS_RETURN_IF_ERROR(internal::conv2d_run_backward_filter(job));
  if (grad_bias != nullptr) {
    RLS_RETURN_IF_ERROR(f32_column_sum(internal::conv2d_rows(s), s.out_c, grad_output, grad_bias));
  }
  return Status::Ok();
}

}  // namespace rls::kernels
