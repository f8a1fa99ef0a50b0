// The kernel table: for each kernel path, every kernel entry the runtime calls, filled once at
// compile time (constant tables, no start-up code: firmware has no guarantee about static
// initialisation order) and read by every dispatch site, so that a machine runs exactly what its
// table says (XNNPACK's gemm-config is the model). Each entry names whose code it is ("avx2+fma",
// "avx512", "avx512-vnni", "neon", "cortexm-dsp", "cortexm-mve" or "scalar", the reference), and
// logs, the plan and the bench print the table (kernel_table_describe), so a scalar entry on a
// SIMD path is visible rather than silently slow.
// Entries point at the per-ISA functions of the *_internal.h headers; only the dispatchers
// (kernels/*.cc) call them. Not entries: the TD Huber loss and max/argmax over the actions, loops
// over one batch (32 x 4 values, a negligible part of a step) whose double-precision sums are
// defined by their order; they are the same portable code on every path.
//
// Names in kernels/ a newcomer cannot read:
// - direct (*_direct, direct*.cc): batch-1 inference layers, no im2col matrix, no GEMM (direct.h).
// - gemm_small's "direct path" is another thing: a small GEMM read in place, without packing.
// - s8w_*: int8 weights on f32 activations (s8_conv2d: int8 weights on the uint8 frame).
// - s16_*: int16 activations x int8 weights, exact int32 sums (direct_s16.h, quantize.h).
// - s16s8_gemv: the int16 x int8 GEMV micro-kernel the host paths' s16_* layers loop over.
// - rows_2/3/4, rows_5: Cortex-M dense loops, that many weight rows against one input row
//   (direct_cortexm_dsp_dense.cc on the M7's DSP extension, direct_s16_cortexm_mve.cc on Helium).
// - gemm_avx512_finish.h: the AVX-512 blocked GEMM's epilogue (alpha, beta C, bias, ReLU, mask).
// - models/layer_table.h (Table I's shapes) and models/network_layers.h (the fc layers' GEMM
//   shapes) share one namespace, rls::models::layers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "kernels/kernel_path.h"
#include "runtime/status.h"

namespace rls::kernels {

// The entries' function types: what each path's code for an entry takes (the arguments are
// already validated by the dispatcher).
// One worker's scratch for any sub-block of a shape (bytes, a multiple of 64).
using GemmWorkerScratchFn = size_t (*)(const GemmShape&);
// Blocked f32 GEMM, one block on the calling thread with that worker's scratch.
using GemmFn = void (*)(const GemmShape&, const float* a, const float* b, float* c,
                        const GemmEpilogue&, float* scratch);
// Direct path for small products, tried on the caller's whole shape before any split: true when
// it took the shape.
using GemmSmallFn = bool (*)(const GemmShape&, const float* a, const float* b, float* c,
                             const GemmEpilogue&);
// Rows [begin, end) of y = relu?(W x + bias), W [n][ldw].
using GemvRowsFn = void (*)(int begin, int end, int k, int ldw, const float* w, const float* x,
                            const float* bias, bool relu, float* y);
// im2col rows [row_begin, row_end) x patch columns [col_begin, col_end), and col2im's add.
using Im2colFn = void (*)(const Conv2dShape&, const float* input, int row_begin, int row_end,
                          int col_begin, int col_end, float* cols, ptrdiff_t ldcols);
// The same from uint8 planes (conv2d.h's U8Planes).
using Im2colU8Fn = void (*)(const Conv2dShape&, const U8Planes& input, int row_begin, int row_end,
                            int col_begin, int col_end, float* cols, ptrdiff_t ldcols);
using Col2imAddFn = void (*)(const Conv2dShape&, const float* cols, int row_begin, int row_end,
                             float* grad_input);
// The elementwise loops around the GEMMs (kernels/elementwise.h), bit-identical on every path.
using FromU8Fn = void (*)(size_t count, const uint8_t* in, float scale, float* out);
using BiasReluFn = void (*)(int rows, int cols, const float* bias, bool relu, float* data);
using ReluBackwardFn = void (*)(size_t count, const float* output, float* grad);
using ColumnSumFn = void (*)(int rows, int cols, const float* grad, float* grad_bias);
using CentredRmspropFn = void (*)(size_t count, float lr, float rho, float epsilon, float* p,
                                  const float* grad, float* g, float* g2);
// Batch-1 f32 layers read in place from a weight file (kernels/direct.h).
using F32Conv2dDirectFn = void (*)(const Conv2dShape&, const float* input, const float* weights,
                                   const float* bias, bool relu, float* output);
using F32Conv2dDirectU8Fn = void (*)(const Conv2dShape&, const uint8_t* input, float input_scale,
                                     const float* weights, const float* bias, bool relu,
                                     float* output);
using F32DenseDirectFn = void (*)(int batch, int in, int out, const float* x, const float* weights,
                                  const float* bias, bool relu, float* y);
// The int16 x int8 GEMV micro-kernel of the host paths' int16 layers (direct_s16_internal.h).
using S16s8GemvFn = void (*)(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum);
// Whole int16-activation layers (kernels/direct_s16.h); false: shape or alignment outside the
// code's fast loop, and the dispatcher runs the reference.
using S16Conv2dFn = bool (*)(const Conv2dShape&, const int16_t* input, float input_scale,
                             const int8_t* weights, const float* w_scales, const float* bias,
                             bool relu, float* output, void* scratch, size_t scratch_bytes);
using S16DenseFn = bool (*)(int batch, int in, int out, const int16_t* x, float x_scale,
                            const int8_t* weights, const float* w_scales, const float* bias,
                            bool relu, float* y, void* scratch, size_t scratch_bytes);
// The int8 file's activations (kernels/quantize.h): the per-frame int16 quantisation and the
// frame's widening.
using S16QuantizeFn = Status (*)(int count, const float* y, int q_max, int16_t* q, float* scale);
using S16WidenU8Fn = void (*)(int count, const uint8_t* bytes, int16_t* q);
// The int8-weight layers of kernels/direct.h.
using S8Conv2dFn = void (*)(const Conv2dShape&, const uint8_t* input, float input_scale,
                            const int8_t* weights, const float* w_scales, const float* bias,
                            bool relu, float* output);
using S8wConv2dFn = void (*)(const Conv2dShape&, const float* input, const int8_t* weights,
                             const float* w_scales, const float* bias, bool relu, float* output);
using S8wDenseFn = void (*)(int batch, int in, int out, const float* x, const int8_t* weights,
                            const float* w_scales, const float* bias, bool relu, float* y);

// The one list of entries: X(field, name, function type). The table's fields, their count and
// the names logs and summary.json print all come from it, so an entry is added by one line here
// (and its code in each path's table).
#define RLS_KERNEL_ENTRIES(X)                                          \
  X(gemm, "gemm", GemmFn)                                              \
  X(gemm_small, "gemm_small", GemmSmallFn)                             \
  X(gemv_rows, "gemv", GemvRowsFn)                                     \
  X(im2col, "im2col", Im2colFn)                                        \
  X(im2col_u8, "im2col_u8", Im2colU8Fn)                                \
  X(col2im_add, "col2im", Col2imAddFn)                                 \
  X(from_u8, "from_u8", FromU8Fn)                                      \
  X(bias_relu, "bias_relu", BiasReluFn)                                \
  X(relu_backward, "relu_backward", ReluBackwardFn)                    \
  X(column_sum, "column_sum", ColumnSumFn)                             \
  X(centred_rmsprop, "centred_rmsprop", CentredRmspropFn)              \
  X(f32_conv2d_direct, "f32_conv2d_direct", F32Conv2dDirectFn)         \
  X(f32_conv2d_direct_u8, "f32_conv2d_direct_u8", F32Conv2dDirectU8Fn) \
  X(f32_dense_direct, "f32_dense_direct", F32DenseDirectFn)            \
  X(s16s8_gemv, "s16s8_gemv", S16s8GemvFn)                             \
  X(s16_conv2d, "s16_conv2d", S16Conv2dFn)                             \
  X(s16_dense, "s16_dense", S16DenseFn)                                \
  X(s16_quantize, "s16_quantize", S16QuantizeFn)                       \
  X(s16_widen_u8, "s16_widen_u8", S16WidenU8Fn)                        \
  X(s8_conv2d, "s8_conv2d", S8Conv2dFn)                                \
  X(s8w_conv2d, "s8w_conv2d", S8wConv2dFn)                             \
  X(s8w_dense, "s8w_dense", S8wDenseFn)

template <typename Fn>
struct KernelEntry {
  Fn fn;            // null only where the dispatcher runs the reference itself
  const char* isa;  // whose code serves this entry
};

struct KernelTable {
  KernelPath path;

  // The blocked GEMM's micro-tile (rows and columns, the granularity of the worker split) and
  // one worker's scratch for any sub-block of a shape.
  int gemm_mr;
  int gemm_nr;
  GemmWorkerScratchFn gemm_worker_scratch;

#define RLS_KERNEL_ENTRY_FIELD(field, name, Fn) KernelEntry<Fn> field;
  RLS_KERNEL_ENTRIES(RLS_KERNEL_ENTRY_FIELD)
#undef RLS_KERNEL_ENTRY_FIELD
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
#define RLS_KERNEL_ENTRY_COUNT(field, name, Fn) +1
constexpr int kKernelEntryCount = 0 RLS_KERNEL_ENTRIES(RLS_KERNEL_ENTRY_COUNT);
#undef RLS_KERNEL_ENTRY_COUNT
void kernel_table_entries(const KernelTable& table, KernelEntryInfo (&out)[kKernelEntryCount]);
// One line: "avx2+fma: gemm 6x16 avx2+fma, gemm_small avx2+fma, ...; scalar entries: s16_conv2d,
// ..." (the names of those served by portable code, or "none"). Returns the length snprintf would
// give.
int kernel_table_describe(const KernelTable& table, char* out, size_t size);

}  // namespace rls::kernels
