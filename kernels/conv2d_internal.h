// What the conv2d files share: how each pass divides its rows and its scratch over workers
// (conv2d_plan.cc) and the job its worker tasks run on (conv2d.cc). Internal to kernels/.
#pragma once

#include <atomic>
#include <cstddef>

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"
#include "kernels/work_share.h"
#include "runtime/parallel.h"
#include "runtime/status.h"

namespace rls::kernels::internal {

// A chunk of im2col (or its gradient) of about this size stays in a 1 MB L2 next to the packed
// weights and the output rows it produces.
constexpr size_t kConvChunkBytes = 384 * 1024;
// Row chunks are multiples of every path's tile height (6 for AVX2, 8 for NEON).
constexpr int kConvRowUnit = 24;
// The backward filter pass sums dW^T over row chunks in this many fixed groups of consecutive
// chunks, one partial sum each, added in group order at the end: the groups are the work split
// (each worker builds and multiplies whole rows, and packs only its own rows of dY), and because
// they depend on the shape only, so do the bits.
constexpr int kConvFilterGroups = 2;

// Output rows of the forward pass: the rows of im2col.
inline int conv2d_rows(const Conv2dShape& s) {
  return s.batch * s.out_h() * s.out_w();
}

// A 1x1 stride-1 unpadded convolution reads its input as the im2col matrix itself.
inline bool conv2d_input_is_cols(const Conv2dShape& s) {
  return s.kernel_h == 1 && s.kernel_w == 1 && s.stride == 1 && s.pad == 0;
}

int conv2d_runner_workers();

// The GEMMs of the passes. `rows` is a chunk's row count. The backward filter's dW^T rows are all
// patch positions; a chunk of im2col is read with row length patch().
GemmShape conv2d_forward_gemm(const Conv2dShape& s, int rows);
GemmShape conv2d_backward_data_gemm(const Conv2dShape& s, int rows);
GemmShape conv2d_backward_filter_gemm(const Conv2dShape& s, int rows);
// The 1x1 case reads the input in place as B: dW = dY^T * input.
GemmShape conv2d_pointwise_backward_filter(const Conv2dShape& s);

// How one pass divides its work and its scratch.
struct ConvPlan {
  int workers = 1;
  int chunk = 0;           // rows per chunk
  size_t chunk_bytes = 0;  // the aligned chunk buffer
  size_t gemm_bytes = 0;   // the chunk GEMM's scratch
  int groups = 0;          // backward filter: row-chunk groups (kConvFilterGroups or fewer)
  // The work units (StealingQueue), from the shape only: the forward pass's kConvRowUnit rows,
  // the backward data pass's images (col2im of one image never races another's), the backward
  // filter pass's groups; a worker takes up to `run` of them at a time (a chunk's worth).
  int units = 0;
  int run = 1;
  size_t partial_bytes = 0;  // backward filter: one group's dW^T partial sum, aligned
  size_t worker_bytes() const { return chunk_bytes + gemm_bytes; }
  // The workers' areas, then the groups' partial sums.
  size_t total_bytes() const {
    return worker_bytes() * static_cast<size_t>(workers) +
           partial_bytes * static_cast<size_t>(groups) + 64;
  }
};
using ConvPlanMaker = ConvPlan (*)(const Conv2dShape&, int workers);

ConvPlan conv2d_forward_plan(const Conv2dShape& s, int workers);
ConvPlan conv2d_backward_data_plan(const Conv2dShape& s, int workers);
ConvPlan conv2d_backward_filter_plan(const Conv2dShape& s, int workers);

// The largest worker count (up to the runner's) whose scratch fits the caller's buffer; *base is
// the scratch aligned to 64 bytes.
Status conv2d_fit_plan(const char* what, const Conv2dShape& s, ConvPlanMaker make, void* scratch,
                       size_t scratch_bytes, ConvPlan* plan, unsigned char** base);

Status conv2d_check_pointers(const char* what, const void* x, const char* x_name, const void* y,
                             const char* y_name, const void* z, const char* z_name);

struct ConvJob {
  const Conv2dShape* shape = nullptr;
  ConvPlan plan;
  unsigned char* scratch = nullptr;
  const float* input = nullptr;        // forward, backward filter
  U8Planes u8_input;                   // instead of input when u8_input.planes is set
  const float* weights = nullptr;      // forward, backward data
  const float* bias = nullptr;         // forward
  bool relu = false;                   // forward
  const float* grad_output = nullptr;  // backward
  float* out = nullptr;                // output, grad_input or grad_weights
  StealingQueue* queue = nullptr;      // the units of the pass, set by conv2d_run
  std::atomic<bool> failed{false};
  Status failure;  // the first failed chunk's Status, written by the worker that set `failed`

  float* chunk_buffer(int worker) const {
    return reinterpret_cast<float*>(scratch + plan.worker_bytes() * worker);
  }
  void* gemm_scratch(int worker) const {
    return plan.gemm_bytes == 0 ? nullptr
                                : scratch + plan.worker_bytes() * worker + plan.chunk_bytes;
  }
  float* partial(int group) const {
    return reinterpret_cast<float*>(scratch + plan.worker_bytes() * plan.workers +
                                    plan.partial_bytes * group);
  }
  // im2col rows [r0, r1), all columns, from whichever input the job has.
  void im2col(int r0, int r1, float* cols) const;
  void run_gemm(int worker, const GemmShape& g, const float* a, const float* b, float* c,
                const GemmEpilogue& e);
};

void conv2d_forward_task(void* context, int worker, int);
void conv2d_backward_data_task(void* context, int worker, int);
// Runs a task on the plan's workers; the first failed chunk's Status, if any.
Status conv2d_run(ConvJob& job, ParallelTask task);
// The backward filter pass: the groups' partial sums on the plan's workers, then dW from them.
Status conv2d_run_backward_filter(ConvJob& job);

}  // namespace rls::kernels::internal
