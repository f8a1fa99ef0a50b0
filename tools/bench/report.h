// Everything one run measured, the figures derived from it (ratios, efficiency, the issue's
// targets), the table for people and the JSON for tools.
#pragma once

#include <string>
#include <vector>

#include "tools/bench/bench_util.h"
#include "tools/bench/conv_cases.h"
#include "tools/bench/epoch_cases.h"
#include "tools/bench/gemm_cases.h"
#include "tools/bench/serve_cases.h"
#include "tools/bench/step_cases.h"
#include "tools/bench/torch_peer.h"

namespace rls::tools::bench {

struct BenchReport {
  std::string command;
  std::string kernel_path;
  std::string kernel_table;  // kernels::kernel_table_describe's line for the run's path
  std::string cpu;
  int hardware_threads = 0;
  double load_start = kMissing;  // 1-minute load average when the run started and ended
  double load_end = kMissing;
  std::string openblas;           // OpenBLAS's config string, "" when not linked
  std::string openblas_coretype;  // the kernels OpenBLAS chose (openblas_get_corename())
  std::string openblas_env;       // what became of OPENBLAS_CORETYPE/L2_SIZE (openblas_env.h)
  TimingOptions timing;
  std::string cases;
  int history = 1;  // frames per state in the step, GEMM, conv, inference and epoch cases

  double fma_peak_gflops[2] = {kMissing, kMissing};
  double fma_peak_gflops_cpu = kMissing;  // one thread, over its CPU time
  // The same loop on 512-bit vectors (NaN without AVX-512).
  double fma_peak_gflops_avx512[2] = {kMissing, kMissing};
  double fma_peak_gflops_avx512_cpu = kMissing;
  std::vector<GemmResult> gemm;
  std::vector<ConvResult> conv;
  StepResults step;
  InferenceResults inference;
  EpochResults epoch;
  // The same cases on the AVX2+FMA path when the run's path is another one (AVX-512): the two
  // side by side from one run. Empty when the run's path is AVX2 itself or the CPU lacks it.
  bool avx2_beside = false;
  InferenceResults inference_avx2;
  EpochResults epoch_avx2;
  ServeResults serve;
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

// Shared by the table and the JSON: NaN when either side is missing.
double ratio(double a, double b);
double gflops_of(double gflop, double ms);
double min_gemm_ratio(const BenchReport& report, bool cpu);  // worst rlshape/OpenBLAS, 1t
bool gemm_threads_identical(const BenchReport& report);
// The FMA peak of the active kernel path's vectors (AVX-512 on an AVX-512 path), 1t wall and CPU.
double active_fma_peak(const BenchReport& report, bool cpu);

// The AVX2+FMA path's figures: the run's own when it ran on AVX2, else those taken beside.
const InferenceResults& avx2_inference(const BenchReport& report);
const EpochResults& avx2_epoch(const BenchReport& report);

// Both drawn from the one table of values in report_fields.h.
void print_report(const BenchReport& report);
bool write_json(const BenchReport& report, const std::string& path);

}  // namespace rls::tools::bench
