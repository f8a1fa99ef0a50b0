// Everything one run measured, the figures derived from it (ratios, efficiency, the issue's
// targets), the table for people and the JSON for tools.
#pragma once

#include <string>
#include <vector>

#include "tools/bench/bench_util.h"
#include "tools/bench/conv_cases.h"
#include "tools/bench/gemm_cases.h"
#include "tools/bench/step_cases.h"
#include "tools/bench/torch_peer.h"

namespace rls::bench {

struct BenchReport {
  std::string command;
  std::string kernel_path;
  std::string cpu;
  int hardware_threads = 0;
  double load_start = kMissing;  // 1-minute load average when the run started and ended
  double load_end = kMissing;
  std::string openblas;  // OpenBLAS's config string, "" when not linked
  TimingOptions timing;
  std::string cases;

  double fma_peak_gflops[2] = {kMissing, kMissing};
  double fma_peak_gflops_cpu = kMissing;  // one thread, over its CPU time
  std::vector<GemmResult> gemm;
  std::vector<ConvResult> conv;
  StepResults step;
  InferenceResults inference;
  TorchResults torch;
  double step_gflop = 0;     // GEMM work of one training step
  double forward_gflop = 0;  // of one forward pass (what shaping adds twice to the PyTorch step)
};

// The targets, each measured figure against its bound (NaN when not measured).
struct Target {
  const char* key;
  const char* what;
  double value;
  double bound;
  bool at_most;  // value <= bound (else value >= bound)
  // The same figure from one-thread CPU times (NaN where it has no such form): on a machine
  // shared with other work it shows what the wall-clock figure would be on an idle one.
  double value_cpu;
  bool measured() const { return present(value); }
  bool met() const { return at_most ? value <= bound : value >= bound; }
};
std::vector<Target> targets(const BenchReport& report);

void print_report(const BenchReport& report);
bool write_json(const BenchReport& report, const std::string& path);

}  // namespace rls::bench
