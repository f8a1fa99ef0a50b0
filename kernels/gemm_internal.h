// What gemm.cc hands each instruction-set path: an already validated GEMM (possibly a sub-block of
// the caller's, with pointers moved to its first row and column) and that worker's own scratch.
// Not part of the public API; only the files of kernels/ include it.
#pragma once

#include <cstddef>

#include "kernels/gemm.h"

namespace rls::kernels::internal {

// The GEMM on the calling thread only, for callers that split work themselves (conv2d runs
// im2col and the GEMM of one chunk on the same worker so the chunk stays in its cache).
// The scratch query includes the 64 bytes of alignment slack; 0 when the path needs none.
size_t f32_gemm_serial_scratch_bytes(const GemmShape& shape);
Status f32_gemm_serial(const GemmShape& shape, const float* a, const float* b, float* c,
                       const GemmEpilogue& epilogue, void* scratch, size_t scratch_bytes);

// The epilogue's own checks (bias and mask pointers, ldm, no overlap with C).
Status f32_gemm_validate_epilogue(const GemmShape& shape, const float* c,
                                  const GemmEpilogue& epilogue);

// Scratch one worker of a path needs for any sub-block of `shape` (bytes, a multiple of 64 so
// that every worker's slice stays aligned). A sub-block never needs more than the whole shape.
size_t f32_gemm_avx512_worker_scratch_bytes(const GemmShape& shape);
size_t f32_gemm_avx2_worker_scratch_bytes(const GemmShape& shape);
size_t f32_gemm_neon_worker_scratch_bytes(const GemmShape& shape);

// Compute one block. The k dimension is never split, and the k blocking depends on k alone, so each
// element of C sees the same sequence of operations whatever block it falls in: this is what makes
// results independent of the worker count.
void f32_gemm_avx512_block(const GemmShape& shape, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue, float* scratch);
void f32_gemm_avx2_block(const GemmShape& shape, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue, float* scratch);
void f32_gemm_neon_block(const GemmShape& shape, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue, float* scratch);
// The direct path for small products, run by f32_gemm on the whole shape on the calling thread:
// true when it took the shape, false to use the blocked path. gemm_small_loops.h with each ISA's
// own register tiles (gemm_small_avx512.cc, gemm_small_avx2.cc, gemm_small_neon.cc).
bool f32_gemm_avx512_small(const GemmShape& shape, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue);
bool f32_gemm_avx2_small(const GemmShape& shape, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue);
bool f32_gemm_neon_small(const GemmShape& shape, const float* a, const float* b, float* c,
                         const GemmEpilogue& epilogue);
// The reference on a validated block (no argument checks).
void f32_gemm_scalar_block(const GemmShape& shape, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue);

}  // namespace rls::kernels::internal
