// The kernel table: for each kernel path, every kernel entry the runtime calls, filled once at
// compile time (constant tables, no start-up code: firmware has no guarantee about static
// initialisation order) and read by every dispatch site, so that a machine runs exactly what its
// table says (XNNPACK's gemm-config is the model). Each entry names whose code it is ("avx2+fma",
// "avx512", "avx512-vnni", "neon", "cortexm-dsp" or "scalar", the reference), and logs, the plan
// and the bench print the table (kernel_table_describe), so a scalar entry on a SIMD path is
// visible rather than silently slow.
// Entries point at the per-ISA functions of the *_internal.h headers; only the dispatchers
// (kernels/*.cc) call them. Not entries: the TD Huber loss and max/argmax over the actions, loops
// over one batch (32 x 4 values, under a microsecond a step) whose double-precision sums are
// defined by their order; they are the same portable code on every path.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "kernels/kernel_path.h"

namespace rls::kernels {

template <typename Fn>
struct KernelEntry {
  Fn fn;            // null only where the dispatcher runs the reference layer itself
  const char* isa;  // whose code serves this entry
};

struct KernelTable {
  KernelPath path;

  // Blocked f32 GEMM: the micro-tile (rows and columns, the granularity of the worker split),
  // one worker's scratch for any sub-block of a shape, and one block on the calling thread.
  int gemm_mr;
  int gemm_nr;
  size_t (*gemm_worker_scratch)(const GemmShape&);
  KernelEntry<void (*)(const GemmShape&, const float*, const float*, float*, const GemmEpilogue&,
                       float*)>
      gemm;
  // Direct path for small products, tried on the caller's whole shape before any split: true
  // when it took the shape. Null fn: none (the blocked path is the only one).
  KernelEntry<bool (*)(const GemmShape&, const float*, const float*, float*, const GemmEpilogue&)>
      gemm_small;

  // Rows [begin, end) of y = relu?(W x + bias), W [n][ldw].
  KernelEntry<void (*)(int, int, int, int, const float*, const float*, const float*, bool, float*)>
      gemv_rows;

  // im2col rows [row_begin, row_end) x patch columns [col_begin, col_end), and col2im's add.
  KernelEntry<void (*)(const Conv2dShape&, const float*, int, int, int, int, float*, ptrdiff_t)>
      im2col;
  KernelEntry<void (*)(const Conv2dShape&, const float*, int, int, float*)> col2im_add;

  // The elementwise loops around the GEMMs (kernels/elementwise.h), bit-identical on every path.
  KernelEntry<void (*)(size_t, const uint8_t*, float, float*)> from_u8;
  KernelEntry<void (*)(int, int, const float*, bool, float*)> bias_relu;
  KernelEntry<void (*)(size_t, const float*, float*)> relu_backward;
  KernelEntry<void (*)(int, int, const float*, float*)> column_sum;
  KernelEntry<void (*)(size_t, float, float, float, float*, const float*, float*, float*)>
      centred_rmsprop;

  // Batch-1 f32 layers read in place from a weight file (kernels/direct.h): a convolution of an
  // f32 or a u8 (scaled) input, and a dense layer.
  KernelEntry<void (*)(const Conv2dShape&, const float*, const float*, const float*, bool, float*)>
      f32_conv2d_direct;
  KernelEntry<void (*)(const Conv2dShape&, const uint8_t*, float, const float*, const float*, bool,
                       float*)>
      f32_conv2d_direct_u8;
  KernelEntry<void (*)(int, int, int, const float*, const float*, const float*, bool, float*)>
      f32_dense_direct;

  // Batch-1 int16-activation layers (kernels/direct_s16.h). Host paths: the int16 x int8 GEMV
  // micro-kernel under one gathering driver; the DSP path: whole layers (false: shape or
  // alignment outside its fast loop). Null fn: the reference layer.
  KernelEntry<void (*)(int, int, const int16_t*, const int8_t*, int32_t*)> s16s8_gemv;
  KernelEntry<bool (*)(const Conv2dShape&, const int16_t*, float, const int8_t*, const float*,
                       const float*, bool, float*, void*, size_t)>
      s16_conv2d_layer;
  KernelEntry<bool (*)(int, int, int, const int16_t*, float, const int8_t*, const float*,
                       const float*, bool, float*, void*, size_t)>
      s16_dense_layer;
};

// The table of a path (the scalar table for one this build lacks); on avx512, the VNNI variant
// when the CPU has it.
const KernelTable& kernel_table_for(KernelPath path);
// The table of active_kernel_path(): what every dispatch site reads.
const KernelTable& kernel_table();

// The entries by name with the code serving each, for logs and JSON.
struct KernelEntryInfo {
  const char* name;
  const char* isa;
};
constexpr int kKernelEntryCount = 16;
void kernel_table_entries(const KernelTable& table, KernelEntryInfo (&out)[kKernelEntryCount]);
// One line: "avx2+fma: gemm 6x16 avx2+fma, gemm_small avx2+fma, ..., scalar entries: none" (or
// the names of those still served by the reference). Returns the length snprintf would give.
int kernel_table_describe(const KernelTable& table, char* out, size_t size);
// How many entries the reference serves on this table's path (0 is the goal on SIMD paths).
int kernel_table_scalar_entries(const KernelTable& table);

}  // namespace rls::kernels
