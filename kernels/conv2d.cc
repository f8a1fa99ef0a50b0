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
#include "kernels/conv2d.h"

#include <atomic>
#include <cstdint>

#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"
#include "kernels/im2col.h"
#include "kernels/kernel_path.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

// A chunk of im2col (or its gradient) of about this size stays in a 1 MB L2 next to the packed
// weights and the output rows it produces.
constexpr size_t kChunkBytes = 384 * 1024;
// Row chunks are multiples of every path's tile height (6 for AVX2, 8 for NEON).
constexpr int kRowUnit = 24;
// The backward filter pass splits dW^T's rows (patch positions) over workers in these units.
constexpr int kPatchUnit = 8;

size_t align64(size_t bytes) {
  return (bytes + 63) & ~size_t{63};
}

int rows_of(const Conv2dShape& s) {
  return s.batch * s.out_h() * s.out_w();
}

// A 1x1 stride-1 unpadded convolution reads its input as the im2col matrix itself.
bool input_is_cols(const Conv2dShape& s) {
  return s.kernel_h == 1 && s.kernel_w == 1 && s.stride == 1 && s.pad == 0;
}

int runner_workers() {
  ParallelRunner* runner = parallel_runner();
  return runner == nullptr ? 1 : runner->worker_count();
}

// Rows per chunk when a chunk row holds `width` floats.
int chunk_rows(int width, int rows) {
  int r = static_cast<int>(kChunkBytes / (static_cast<size_t>(width) * sizeof(float)));
  r = r < kRowUnit ? kRowUnit : r / kRowUnit * kRowUnit;
  return r < rows ? r : rows;
}

GemmShape forward_gemm(const Conv2dShape& s, int rows) {
  GemmShape g;
  g.m = rows;
  g.n = s.out_c;
  g.k = s.patch();
  g.trans_b = true;  // weights are [out_c][patch]
  g.lda = g.k;
  g.ldb = g.k;
  g.ldc = g.n;
  return g;
}

GemmShape backward_data_gemm(const Conv2dShape& s, int rows) {
  GemmShape g;
  g.m = rows;
  g.n = s.patch();
  g.k = s.out_c;
  g.lda = g.k;
  g.ldb = g.n;
  g.ldc = g.n;
  return g;
}

// Rows [c0, c0 + cols) of dW^T over `rows` rows of im2col (stored [rows][cols]) and dY.
GemmShape backward_filter_gemm(const Conv2dShape& s, int rows, int cols) {
  GemmShape g;
  g.m = cols;
  g.n = s.out_c;
  g.k = rows;
  g.trans_a = true;
  g.lda = cols;
  g.ldb = s.out_c;
  g.ldc = s.out_c;
  return g;
}

// The 1x1 case reads the input in place as B: dW = dY^T * input.
GemmShape pointwise_backward_filter(const Conv2dShape& s) {
  GemmShape g;
  g.m = s.out_c;
  g.n = s.patch();
  g.k = s.batch * s.out_h() * s.out_w();
  g.trans_a = true;  // grad_output is [M][out_c]
  g.lda = s.out_c;
  g.ldb = g.n;
  g.ldc = g.n;
  return g;
}

// How one pass divides its work and its scratch.
struct Plan {
  int workers = 1;
  int chunk = 0;                 // rows per chunk
  int cols_per_worker = 0;       // backward filter only
  size_t chunk_bytes = 0;        // the aligned chunk buffer (backward filter: and dW^T rows)
  size_t transposed_offset = 0;  // backward filter: where the dW^T rows start
  size_t gemm_bytes = 0;         // the chunk GEMM's scratch
  size_t worker_bytes() const { return chunk_bytes + gemm_bytes; }
  size_t total_bytes() const { return worker_bytes() * static_cast<size_t>(workers) + 64; }
};

int cap_workers(int workers, int units) {
  if (workers > units) workers = units;
  return workers < 1 ? 1 : workers;
}

Plan forward_plan(const Conv2dShape& s, int workers) {
  Plan p;
  const int rows = rows_of(s);
  p.workers = cap_workers(workers, (rows + kRowUnit - 1) / kRowUnit);
  p.chunk = chunk_rows(s.patch(), rows);
  p.chunk_bytes = align64(static_cast<size_t>(p.chunk) * s.patch() * sizeof(float));
  p.gemm_bytes = internal::f32_gemm_serial_scratch_bytes(forward_gemm(s, p.chunk));
  return p;
}

Plan backward_data_plan(const Conv2dShape& s, int workers) {
  Plan p;
  p.workers = cap_workers(workers, s.batch);
  p.chunk = chunk_rows(s.patch(), rows_of(s));
  p.chunk_bytes = align64(static_cast<size_t>(p.chunk) * s.patch() * sizeof(float));
  p.gemm_bytes = internal::f32_gemm_serial_scratch_bytes(backward_data_gemm(s, p.chunk));
  return p;
}

Plan backward_filter_plan(const Conv2dShape& s, int workers) {
  Plan p;
  // Patch positions in groups of 8: equal shares for the DQN's patches (64, 512, 576) on 2
  // workers, and whole kernel rows of conv1 (8 floats), which im2col copies without clipping.
  const int units = (s.patch() + kPatchUnit - 1) / kPatchUnit;
  p.workers = cap_workers(workers, units);
  const int cols = (units + p.workers - 1) / p.workers * kPatchUnit;
  p.cols_per_worker = cols < s.patch() ? cols : s.patch();
  // The chunk depends on the shape only (it decides the summation order of dW).
  p.chunk = chunk_rows(s.patch(), rows_of(s));
  p.transposed_offset = align64(static_cast<size_t>(p.chunk) * p.cols_per_worker * sizeof(float));
  p.chunk_bytes = p.transposed_offset +
                  align64(static_cast<size_t>(p.cols_per_worker) * s.out_c * sizeof(float));
  p.gemm_bytes =
      internal::f32_gemm_serial_scratch_bytes(backward_filter_gemm(s, p.chunk, p.cols_per_worker));
  return p;
}

// The largest worker count (up to the plan's) whose scratch fits the caller's buffer.
Status fit_plan(const char* what, const Conv2dShape& s, Plan (*make)(const Conv2dShape&, int),
                void* scratch, size_t scratch_bytes, Plan* plan, unsigned char** base) {
  *plan = make(s, runner_workers());
  const size_t one_worker = make(s, 1).total_bytes();
  if (scratch == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: scratch is null, need %s B", what,
                         grouped(one_worker).text);
  }
  while (plan->workers > 1 && plan->total_bytes() > scratch_bytes) {
    *plan = make(s, plan->workers - 1);
  }
  if (plan->total_bytes() > scratch_bytes) {
    return Status::Error(StatusCode::kOutOfMemory, "%s: scratch has %s B, need %s B", what,
                         grouped(scratch_bytes).text, grouped(one_worker).text);
  }
  const uintptr_t raw = reinterpret_cast<uintptr_t>(scratch);
  *base = static_cast<unsigned char*>(scratch) + (((raw + 63) & ~uintptr_t{63}) - raw);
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

struct ConvJob {
  const Conv2dShape* shape;
  Plan plan;
  unsigned char* scratch;
  const float* input;        // forward, backward filter
  const float* weights;      // forward, backward data
  const float* bias;         // forward
  bool relu;                 // forward
  const float* grad_output;  // backward
  float* out;                // output, grad_input or grad_weights
  std::atomic<bool> failed{false};
  Status failure;  // the first failed chunk's Status, written by the worker that set `failed`

  float* chunk_buffer(int worker) const {
    return reinterpret_cast<float*>(scratch + plan.worker_bytes() * worker);
  }
  void* gemm_scratch(int worker) const {
    return plan.gemm_bytes == 0 ? nullptr
                                : scratch + plan.worker_bytes() * worker + plan.chunk_bytes;
  }
  void run_gemm(int worker, const GemmShape& g, const float* a, const float* b, float* c,
                const GemmEpilogue& e) {
    // Cannot fail after the checks in the entry points; kept as a flag, not a crash.
    Status status = internal::f32_gemm_serial(g, a, b, c, e, gemm_scratch(worker), plan.gemm_bytes);
    if (!status.ok() && !failed.exchange(true, std::memory_order_acq_rel)) failure = status;
  }
};

// [begin, end) of `units` for worker w of n.
void share(int units, int worker, int workers, int* begin, int* end) {
  *begin = static_cast<int>(static_cast<int64_t>(units) * worker / workers);
  *end = static_cast<int>(static_cast<int64_t>(units) * (worker + 1) / workers);
}

void forward_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  const int rows = rows_of(s);
  int begin, end;
  share((rows + kRowUnit - 1) / kRowUnit, worker, job.plan.workers, &begin, &end);
  begin *= kRowUnit;
  end = end * kRowUnit < rows ? end * kRowUnit : rows;
  float* cols = job.chunk_buffer(worker);
  GemmEpilogue e;
  e.bias = job.bias;
  e.relu = job.relu;
  for (int r0 = begin; r0 < end; r0 += job.plan.chunk) {
    const int r1 = r0 + job.plan.chunk < end ? r0 + job.plan.chunk : end;
    internal::f32_im2col(s, job.input, r0, r1, 0, s.patch(), cols, s.patch());
    job.run_gemm(worker, forward_gemm(s, r1 - r0), cols, job.weights,
                 job.out + static_cast<ptrdiff_t>(r0) * s.out_c, e);
  }
}

void backward_data_task(void* context, int worker, int) {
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
    job.run_gemm(worker, backward_data_gemm(s, r1 - r0),
                 job.grad_output + static_cast<ptrdiff_t>(r0) * s.out_c, job.weights, dcols,
                 GemmEpilogue{});
    internal::f32_col2im_add(s, dcols, r0, r1, grad_input);
  }
}

void backward_filter_task(void* context, int worker, int) {
  ConvJob& job = *static_cast<ConvJob*>(context);
  const Conv2dShape& s = *job.shape;
  if (worker >= job.plan.workers) return;
  const int c0 = job.plan.cols_per_worker * worker;
  if (c0 >= s.patch()) return;
  const int c1 =
      c0 + job.plan.cols_per_worker < s.patch() ? c0 + job.plan.cols_per_worker : s.patch();
  const int rows = rows_of(s);
  float* cols = job.chunk_buffer(worker);
  float* transposed =
      reinterpret_cast<float*>(reinterpret_cast<unsigned char*>(cols) + job.plan.transposed_offset);
  for (int r0 = 0; r0 < rows; r0 += job.plan.chunk) {
    const int r1 = r0 + job.plan.chunk < rows ? r0 + job.plan.chunk : rows;
    internal::f32_im2col(s, job.input, r0, r1, c0, c1, cols, c1 - c0);
    GemmShape g = backward_filter_gemm(s, r1 - r0, c1 - c0);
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

Status run(ConvJob& job, ParallelTask task) {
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

// The 1x1 stride-1 case is one GEMM on the tensors as they are.
GemmShape pointwise_backward_data(const Conv2dShape& s) {
  return backward_data_gemm(s, rows_of(s));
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
      rows * s.out_c > kIntMax || patch * s.out_c > kIntMax) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "conv2d: shape too large (%lld output rows, patch %lld)",
                         static_cast<long long>(rows), static_cast<long long>(patch));
  }
  return Status::Ok();
}

size_t f32_conv2d_forward_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  if (input_is_cols(s)) return f32_gemm_scratch_bytes(forward_gemm(s, rows_of(s)));
  return forward_plan(s, runner_workers()).total_bytes();
}

Status f32_conv2d_forward(const Conv2dShape& s, const float* input, const float* weights,
                          const float* bias, bool relu, float* output, void* scratch,
                          size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(
      check_pointers("conv2d forward", input, "input", weights, "weights", output, "output"));
  GemmEpilogue e;
  e.bias = bias;
  e.relu = relu;
  if (input_is_cols(s)) {
    return f32_gemm(forward_gemm(s, rows_of(s)), input, weights, output, e, scratch, scratch_bytes);
  }
  ConvJob job;
  RLS_RETURN_IF_ERROR(
      fit_plan("conv2d forward", s, forward_plan, scratch, scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.input = input;
  job.weights = weights;
  job.bias = bias;
  job.relu = relu;
  job.out = output;
  return run(job, forward_task);
}

size_t f32_conv2d_backward_data_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  if (input_is_cols(s)) return f32_gemm_scratch_bytes(pointwise_backward_data(s));
  return backward_data_plan(s, runner_workers()).total_bytes();
}

Status f32_conv2d_backward_data(const Conv2dShape& s, const float* grad_output,
                                const float* weights, float* grad_input, void* scratch,
                                size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(check_pointers("conv2d backward data", grad_output, "grad_output", weights,
                                     "weights", grad_input, "grad_input"));
  if (input_is_cols(s)) {
    return f32_gemm(pointwise_backward_data(s), grad_output, weights, grad_input, GemmEpilogue{},
                    scratch, scratch_bytes);
  }
  ConvJob job;
  RLS_RETURN_IF_ERROR(fit_plan("conv2d backward data", s, backward_data_plan, scratch,
                               scratch_bytes, &job.plan, &job.scratch));
  job.shape = &s;
  job.grad_output = grad_output;
  job.weights = weights;
  job.out = grad_input;
  return run(job, backward_data_task);
}

size_t f32_conv2d_backward_filter_scratch_bytes(const Conv2dShape& s) {
  if (!conv2d_validate(s).ok()) return 0;
  if (input_is_cols(s)) return f32_gemm_scratch_bytes(pointwise_backward_filter(s));
  return backward_filter_plan(s, runner_workers()).total_bytes();
}

Status f32_conv2d_backward_filter(const Conv2dShape& s, const float* input,
                                  const float* grad_output, float* grad_weights, float* grad_bias,
                                  void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(conv2d_validate(s));
  RLS_RETURN_IF_ERROR(check_pointers("conv2d backward filter", input, "input", grad_output,
                                     "grad_output", grad_weights, "grad_weights"));
  if (input_is_cols(s)) {
    RLS_RETURN_IF_ERROR(f32_gemm(pointwise_backward_filter(s), grad_output, input, grad_weights,
                                 GemmEpilogue{}, scratch, scratch_bytes));
  } else {
    ConvJob job;
    RLS_RETURN_IF_ERROR(fit_plan("conv2d backward filter", s, backward_filter_plan, scratch,
                                 scratch_bytes, &job.plan, &job.scratch));
    job.shape = &s;
    job.input = input;
    job.grad_output = grad_output;
    job.out = grad_weights;
    RLS_RETURN_IF_ERROR(run(job, backward_filter_task));
  }
  if (grad_bias != nullptr) {
    RLS_RETURN_IF_ERROR(f32_column_sum(rows_of(s), s.out_c, grad_output, grad_bias));
  }
  return Status::Ok();
}

}  // namespace rls::kernels
