// OpenBLAS's sgemm on an rlshape GemmShape, when the bench was linked with it.
#pragma once

#include <string>

#include "kernels/gemm.h"

namespace rls::tools::bench {

bool openblas_available();
std::string openblas_config();  // OpenBLAS's own build description, "" when absent
// The core type whose kernels OpenBLAS chose at initialisation (openblas_get_corename(), e.g.
// "Cooperlake" or "Haswell"), "" when absent.
std::string openblas_coretype();
void openblas_set_threads(int threads);
// C = alpha op(A) op(B) + beta C, row-major, exactly the GemmShape's meaning (no epilogue).
void openblas_sgemm(const kernels::GemmShape& shape, const float* a, const float* b, float* c);

}  // namespace rls::tools::bench
