// The three convolution kernels as the network calls them (im2col or col2im included, bias/ReLU
// fused, row chunks sized for L2), one and two threads. Against the bare GEMM of the same shape
// (gemm_cases.h) this shows what the layout change costs.
#pragma once

#include <vector>

#include "runtime/parallel.h"
#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

struct ConvResult {
  const char* name;  // "conv2.forward", "conv2.backward_data", "conv2.backward_filter", ...
  double gflop = 0;  // the GEMM work of one call
  double ms[2] = {kMissing, kMissing};
  double gflops[2] = {kMissing, kMissing};
  bool threads_identical = false;
};

bool run_conv_cases(const TimingOptions& options, int history, ParallelRunner* pool,
                    std::vector<ConvResult>* results);

}  // namespace rls::tools::bench
