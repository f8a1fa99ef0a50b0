// The PyTorch peer (tools/bench/torch_dqn_step.py) run as a child process; its one JSON line
// is parsed for the median step time.
#pragma once

#include <string>

#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

struct TorchOptions {
  std::string python = "/usr/bin/python3";
  std::string anchor;  // empty or missing file: the peer is skipped
  int steps = 50;
  int warmup = 10;
};

struct TorchResults {
  bool ran = false;
  std::string version;                       // torch.__version__
  std::string skipped;                       // why the peer did not run
  double step_ms[2] = {kMissing, kMissing};  // shaping off, threads 1 and 2
  double step_shaping_ms[2] = {kMissing, kMissing};
  // One thread, CPU ms per step: the children's CPU time of a run of `steps` minus that of a run
  // of steps/10, over the difference in steps (import and warm-up cancel). Like the bench's own
  // CPU-time figures, blind to other processes holding the core.
  double step_cpu_ms = kMissing;
  double step_shaping_cpu_ms = kMissing;
  int pinned_cpu = -1;  // the CPU the one-thread runs were pinned to (-1: not pinned)
};

// Runs the peer for every (shaping, threads) pair as its docstring says it is run at its best:
// OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE removed from its environment, OPENBLAS_NUM_THREADS=1
// (PyTorch's own intra-op threads are set by --threads), the one-thread runs pinned to one CPU;
// and glibc's malloc kept from returning freed memory to the system (MALLOC_MMAP_THRESHOLD_,
// MALLOC_TRIM_THRESHOLD_), without which its steps alternate between a fast and a slow mode.
void run_torch_peer(const TorchOptions& options, TorchResults* results);

}  // namespace rls::tools::bench
