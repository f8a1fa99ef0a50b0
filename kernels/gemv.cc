// The dispatched matrix-vector product: argument checks, the split of W's rows over the worker
// pool (each output owned by one worker) and the choice of path.
#include "kernels/gemv.h"

#include <cstdint>

#include "kernels/gemv_internal.h"
#include "kernels/kernel_table.h"
#include "kernels/work_share.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

// Below this many multiply-adds a second worker's wake-up costs more than it saves.
constexpr int64_t kMinParallelMacs = int64_t{1} << 18;

Status validate(const GemvShape& s, const float* w, const float* x, const float* y) {
  if (s.n <= 0 || s.k <= 0 || s.ldw < s.k) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "gemv: sizes must be positive and ldw >= k (n=%d k=%d ldw=%d)", s.n, s.k,
                         s.ldw);
  }
  if (w == nullptr || x == nullptr || y == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "gemv: null pointer (w=%s x=%s y=%s)",
                         w ? "set" : "null", x ? "set" : "null", y ? "set" : "null");
  }
  return Status::Ok();
}

using RowsFn = decltype(&internal::f32_gemv_rows_scalar);

struct GemvJob {
  GemvShape shape;
  const float* w;
  const float* x;
  const float* bias;
  bool relu;
  float* y;
  RowsFn rows;
};

void gemv_task(void* context, int worker, int workers) {
  const GemvJob& j = *static_cast<const GemvJob*>(context);
  // Bands of 4 rows (every path forms each row the same way in any band).
  const int bands = (j.shape.n + 3) / 4;
  const internal::Share<int> own = internal::equal_share(bands, worker, workers);
  const int begin = own.begin * 4;
  const int end = own.end * 4 < j.shape.n ? own.end * 4 : j.shape.n;
  if (begin >= end) return;
  j.rows(begin, end, j.shape.k, j.shape.ldw, j.w, j.x, j.bias, j.relu, j.y);
}

}  // namespace

Status f32_gemv_scalar(const GemvShape& s, const float* w, const float* x, const float* bias,
                       bool relu, float* y) {
  RLS_RETURN_IF_ERROR(validate(s, w, x, y));
  internal::f32_gemv_rows_scalar(0, s.n, s.k, s.ldw, w, x, bias, relu, y);
  return Status::Ok();
}

Status f32_gemv(const GemvShape& s, const float* w, const float* x, const float* bias, bool relu,
                float* y) {
  RLS_RETURN_IF_ERROR(validate(s, w, x, y));
  GemvJob job{s, w, x, bias, relu, y, kernel_table().gemv_rows.fn};
  if (int64_t{s.n} * s.k < kMinParallelMacs) {
    gemv_task(&job, 0, 1);
  } else {
    parallel_run(parallel_runner(), gemv_task, &job);
  }
  return Status::Ok();
}

}  // namespace rls::kernels
