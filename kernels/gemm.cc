// The dispatched GEMM: argument checks, the scratch query, the choice of path and the split of C
// over the worker pool. Each worker owns a rectangle of C (a band of rows or of columns) and runs
// the path's blocked GEMM on it with its own slice of scratch; a worker the host has not let
// start by the time another is done has its band taken over (StealingQueue, run_shared).
#include "kernels/gemm.h"

#include <cstdint>
#include <cstdio>

#include "kernels/gemm_internal.h"
#include "kernels/kernel_path.h"
#include "kernels/kernel_table.h"
#include "kernels/scratch_check.h"
#include "kernels/work_share.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

// Below this many flops a second thread costs more (wake-up, duplicated packing) than it saves.
constexpr int64_t kMinFlopsPerWorker = int64_t{1} << 20;

// Half-open byte extent of a row-major matrix view.
struct Extent {
  uintptr_t begin;
  uintptr_t end;
};

Extent extent_of(const float* p, int rows, int cols, int ld) {
  const uintptr_t begin = reinterpret_cast<uintptr_t>(p);
  const uint64_t elements =
      static_cast<uint64_t>(rows - 1) * static_cast<uint64_t>(ld) + static_cast<uint64_t>(cols);
  // Cast: uintptr_t is 32 bits on Cortex-M, and the view lies inside the address space anyway.
  return {begin, begin + static_cast<uintptr_t>(elements * sizeof(float))};
}

bool overlaps(const Extent& x, const Extent& y) {
  return x.begin < y.end && y.begin < x.end;
}

// Split along the larger dimension (in micro-tiles): with A read in place, a column split costs
// nothing extra, while a row split makes every worker pack all of B, so rows win only when M is
// the long side.
struct Split {
  int workers;
  bool by_rows;
  int units;
  int unit;
};

Split plan_split(const GemmShape& s, const KernelTable& table, int available_workers) {
  Split split;
  const int row_units = (s.m + table.gemm_mr - 1) / table.gemm_mr;
  const int col_units = (s.n + table.gemm_nr - 1) / table.gemm_nr;
  split.by_rows = s.m >= s.n;
  split.units = split.by_rows ? row_units : col_units;
  split.unit = split.by_rows ? table.gemm_mr : table.gemm_nr;
  const int64_t flops = int64_t{2} * s.m * s.n * s.k;
  int64_t workers = available_workers < 1 ? 1 : available_workers;
  if (workers > flops / kMinFlopsPerWorker) workers = flops / kMinFlopsPerWorker;
  if (workers > split.units) workers = split.units;
  split.workers = workers < 1 ? 1 : static_cast<int>(workers);
  return split;
}

// " (m=.. n=.. k=..)": the shape that scratch_check.h's messages name for the GEMM.
struct ShapeText {
  char text[48];
};

ShapeText shape_text(const GemmShape& s) {
  ShapeText t;
  std::snprintf(t.text, sizeof t.text, " (m=%d n=%d k=%d)", s.m, s.n, s.k);
  return t;
}

int runner_workers() {
  ParallelRunner* runner = parallel_runner();
  return runner == nullptr ? 1 : runner->worker_count();
}

struct GemmJob {
  GemmShape shape;
  const float* a;
  const float* b;
  float* c;
  GemmEpilogue epilogue;
  const KernelTable* table;
  Split split;
  unsigned char* scratch;  // 64-byte aligned
  size_t worker_bytes;
  internal::StealingQueue* queue;
};

// Units [first, last) of the split: a band of rows or of columns of C.
void run_gemm_units(const GemmJob& job, int worker, int first, int last) {
  const int begin = first * job.split.unit;
  int end = last * job.split.unit;
  const GemmShape& s = job.shape;
  GemmShape sub = s;
  const float* a = job.a;
  const float* b = job.b;
  float* c = job.c;
  GemmEpilogue epi = job.epilogue;
  if (job.split.by_rows) {
    if (end > s.m) end = s.m;
    if (begin >= end) return;
    sub.m = end - begin;
    a += s.trans_a ? begin : static_cast<ptrdiff_t>(begin) * s.lda;
    c += static_cast<ptrdiff_t>(begin) * s.ldc;
    if (epi.relu_mask != nullptr) epi.relu_mask += static_cast<ptrdiff_t>(begin) * epi.ldm;
  } else {
    if (end > s.n) end = s.n;
    if (begin >= end) return;
    sub.n = end - begin;
    b += s.trans_b ? static_cast<ptrdiff_t>(begin) * s.ldb : begin;
    c += begin;
    if (epi.bias != nullptr) epi.bias += begin;
    if (epi.relu_mask != nullptr) epi.relu_mask += begin;
  }
  float* scratch = job.worker_bytes == 0
                       ? nullptr
                       : reinterpret_cast<float*>(job.scratch + job.worker_bytes * worker);
  job.table->gemm.fn(sub, a, b, c, epi, scratch);
}

// A worker takes its whole share at once (a share packs its operand once), then any share a
// descheduled worker has not started.
void run_gemm_worker(void* context, int worker, int) {
  const GemmJob& job = *static_cast<const GemmJob*>(context);
  if (worker >= job.split.workers) return;
  const int share = (job.split.units + job.split.workers - 1) / job.split.workers;
  int first = 0, last = 0;
  while (job.queue->take(worker, share, &first, &last))
    run_gemm_units(job, worker, first, last);
}

}  // namespace

namespace internal {

Status f32_gemm_validate_epilogue(const GemmShape& s, const float* c, const GemmEpilogue& e) {
  const Extent c_extent = extent_of(c, s.m, s.n, s.ldc);
  if (e.bias != nullptr && overlaps(extent_of(e.bias, 1, s.n, s.n), c_extent)) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: bias (n=%d) overlaps C", s.n);
  }
  if (e.relu_mask != nullptr) {
    if (e.ldm < s.n) {
      return Status::Error(StatusCode::kInvalidArgument, "gemm: relu mask ldm=%d < n=%d", e.ldm,
                           s.n);
    }
    if (overlaps(extent_of(e.relu_mask, s.m, s.n, e.ldm), c_extent)) {
      return Status::Error(StatusCode::kInvalidArgument, "gemm: relu mask overlaps C");
    }
  }
  return Status::Ok();
}

size_t f32_gemm_serial_scratch_bytes(const GemmShape& shape) {
  if (shape.m <= 0 || shape.n <= 0 || shape.k <= 0) return 0;
  const size_t worker_bytes = kernel_table().gemm_worker_scratch(shape);
  return worker_bytes == 0 ? 0 : worker_bytes + 64;
}

Status f32_gemm_serial(const GemmShape& shape, const float* a, const float* b, float* c,
                       const GemmEpilogue& epilogue, void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(f32_gemm_validate(shape, a, b, c));
  RLS_RETURN_IF_ERROR(f32_gemm_validate_epilogue(shape, c, epilogue));
  const KernelTable& table = kernel_table();
  const size_t need = table.gemm_worker_scratch(shape);
  float* aligned_scratch = nullptr;
  if (need != 0) {
    const uintptr_t raw = reinterpret_cast<uintptr_t>(scratch);
    const uintptr_t aligned = (raw + 63) & ~uintptr_t{63};
    if (scratch == nullptr) return scratch_null_error("gemm", need + 64, shape_text(shape).text);
    if (scratch_bytes < need + (aligned - raw)) {
      return scratch_short_error("gemm", scratch_bytes, need + 64, shape_text(shape).text);
    }
    aligned_scratch = reinterpret_cast<float*>(aligned);
  }
  // Never the small path: conv2d calls this per chunk, and chunk shapes may change with the
  // worker count, which must not change the kernel (and so the bits) of any element.
  table.gemm.fn(shape, a, b, c, epilogue, aligned_scratch);
  return Status::Ok();
}

}  // namespace internal

Status f32_gemm_validate(const GemmShape& s, const float* a, const float* b, const float* c) {
  if (s.m <= 0 || s.n <= 0 || s.k <= 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "gemm: sizes must be positive (m=%d n=%d k=%d)", s.m, s.n, s.k);
  }
  const int a_cols = s.trans_a ? s.m : s.k;
  const int b_cols = s.trans_b ? s.k : s.n;
  if (s.lda < a_cols) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: lda=%d < %d (%s, m=%d k=%d)", s.lda,
                         a_cols, s.trans_a ? "trans_a" : "no trans_a", s.m, s.k);
  }
  if (s.ldb < b_cols) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: ldb=%d < %d (%s, k=%d n=%d)", s.ldb,
                         b_cols, s.trans_b ? "trans_b" : "no trans_b", s.k, s.n);
  }
  if (s.ldc < s.n) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: ldc=%d < n=%d", s.ldc, s.n);
  }
  if (a == nullptr || b == nullptr || c == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: null pointer (a=%s b=%s c=%s)",
                         a ? "set" : "null", b ? "set" : "null", c ? "set" : "null");
  }
  const Extent c_extent = extent_of(c, s.m, s.n, s.ldc);
  if (overlaps(c_extent, extent_of(a, s.trans_a ? s.k : s.m, a_cols, s.lda))) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: C overlaps A (m=%d n=%d k=%d)", s.m,
                         s.n, s.k);
  }
  if (overlaps(c_extent, extent_of(b, s.trans_b ? s.n : s.k, b_cols, s.ldb))) {
    return Status::Error(StatusCode::kInvalidArgument, "gemm: C overlaps B (m=%d n=%d k=%d)", s.m,
                         s.n, s.k);
  }
  return Status::Ok();
}

size_t f32_gemm_scratch_bytes(const GemmShape& shape) {
  if (shape.m <= 0 || shape.n <= 0 || shape.k <= 0) return 0;
  const KernelTable& table = kernel_table();
  const size_t worker_bytes = table.gemm_worker_scratch(shape);
  if (worker_bytes == 0) return 0;
  const Split split = plan_split(shape, table, runner_workers());
  // + 64: the caller's pointer need not be aligned; the kernels align it themselves.
  return worker_bytes * static_cast<size_t>(split.workers) + 64;
}

Status f32_gemm(const GemmShape& shape, const float* a, const float* b, float* c,
                const GemmEpilogue& epilogue, void* scratch, size_t scratch_bytes) {
  RLS_RETURN_IF_ERROR(f32_gemm_validate(shape, a, b, c));
  RLS_RETURN_IF_ERROR(internal::f32_gemm_validate_epilogue(shape, c, epilogue));
  GemmJob job;
  job.shape = shape;
  job.a = a;
  job.b = b;
  job.c = c;
  job.epilogue = epilogue;
  job.table = &kernel_table();
  ParallelRunner* runner = parallel_runner();
  job.split = plan_split(shape, *job.table, runner == nullptr ? 1 : runner->worker_count());
  job.worker_bytes = job.table->gemm_worker_scratch(shape);
  job.scratch = nullptr;
  job.queue = nullptr;
  if (job.worker_bytes != 0) {
    if (scratch == nullptr) {
      return internal::scratch_null_error("gemm", job.worker_bytes + 64, shape_text(shape).text);
    }
    const uintptr_t raw = reinterpret_cast<uintptr_t>(scratch);
    const uintptr_t aligned = (raw + 63) & ~uintptr_t{63};
    const size_t usable = scratch_bytes > aligned - raw ? scratch_bytes - (aligned - raw) : 0;
    // Fewer workers than planned is still correct (results do not depend on the split), so a
    // scratch sized for a smaller pool degrades speed, not correctness.
    const size_t fit = usable / job.worker_bytes;
    if (fit == 0) {
      return internal::scratch_short_error("gemm", scratch_bytes, job.worker_bytes + 64,
                                           shape_text(shape).text);
    }
    if (fit < static_cast<size_t>(job.split.workers)) job.split.workers = static_cast<int>(fit);
    job.scratch = reinterpret_cast<unsigned char*>(aligned);
  }
  // After the scratch checks: the small path needs none, but the query and its errors stay those
  // of the blocked path, so a caller's plan does not depend on which kernel runs.
  // Deciding on the caller's shape rather than a worker's sub-block keeps every element on one
  // kernel whatever the worker count.
  const auto small = job.table->gemm_small.fn;
  if (small != nullptr && small(shape, a, b, c, epilogue)) return Status::Ok();
  if (job.split.workers <= 1) {
    run_gemm_units(job, 0, 0, job.split.units);
  } else {
    internal::StealingQueue queue(job.split.units, job.split.workers);
    job.queue = &queue;
    parallel_run_shared(runner, run_gemm_worker, &job);
  }
  return Status::Ok();
}

}  // namespace rls::kernels
