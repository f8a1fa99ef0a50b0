// The GEMMs of one training step at batch 32, each timed whole on rlshape's dispatched GEMM and on
// OpenBLAS, one and two threads. The convolutions appear as the GEMMs over their full im2col
// matrices (conv2d runs the same shapes in L2-sized row chunks; conv_cases.h times that).
#pragma once

#include <vector>

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "models/layer_table.h"
#include "runtime/parallel.h"
#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

// Table I of the paper (models/layer_table.h).
// Layer 0..2 for `batch` inputs of `history` frames (conv1 takes them as its channels).
kernels::Conv2dShape dqn_conv_shape(int layer, int batch, int history);
using models::layers::kFc1In;
using models::layers::kFc1Out;

enum class GemmRole { kForward, kWeightGrad, kInputGrad };
const char* gemm_role_name(GemmRole role);

struct StepGemm {
  const char* name;  // "conv2.dW", ...
  GemmRole role;
  kernels::GemmShape shape;
  // Times this product runs in one training step: forward ones twice (Q' on s', Q on s).
  int per_step;
  double gflop() const;  // one call
};

// Every GEMM of Network::forward/backward, in the order they run (conv1 has no input gradient).
std::vector<StepGemm> step_gemms(int batch, int actions, int history);
// The step's GEMM work: 2 forwards + 1 backward (what PyTorch's step also computes).
double step_gflop(const std::vector<StepGemm>& gemms);
// One forward pass.
double forward_gflop(const std::vector<StepGemm>& gemms);

struct GemmResult {
  StepGemm gemm;
  double rlshape_gflops[2] = {kMissing, kMissing};  // 1 thread, 2 threads
  double openblas_gflops[2] = {kMissing, kMissing};
  double rlshape_ms[2] = {kMissing, kMissing};
  // One thread, over CPU time (see Timing::cpu_median_ms).
  double rlshape_gflops_cpu = kMissing;
  double openblas_gflops_cpu = kMissing;
  bool threads_identical = false;          // 2-thread C bit-identical to 1-thread C
  double rel_diff_vs_openblas = kMissing;  // max |C - C_openblas| / max |C_openblas|
  // The AVX2+FMA path in the same run, one thread (see avx2_side_by_side), and its C against the
  // active path's.
  double avx2_gflops = kMissing;
  double avx2_rel_diff = kMissing;
};

// How the AVX2+FMA figures are had: kMeasured when the active path is another (AVX-512) and this
// CPU has AVX2 (timed under a kernels::PathScope for those figures alone), kSame when
// AVX2 is the active path (the main figures are the AVX2 ones), kAbsent otherwise (n.a.).
enum class Avx2Figures { kMeasured, kSame, kAbsent };
Avx2Figures avx2_side_by_side();

// `pool` has two workers; it is set as the kernels' runner for the 2-thread figures and unset
// again before returning. Returns false (and prints why) when a GEMM fails.
bool run_gemm_cases(const TimingOptions& options, int history, ParallelRunner* pool,
                    std::vector<GemmResult>* results);

}  // namespace rls::tools::bench
