// The figures derived from a run (ratios, efficiency, the targets), shared by both
// reports.
#include "tools/bench/report.h"

namespace rls::tools::bench {

const InferenceResults& avx2_inference(const BenchReport& r) {
  static const InferenceResults kNone;
  if (r.avx2_beside) return r.inference_avx2;
  return r.kernel_path == "avx2+fma" ? r.inference : kNone;
}

const EpochResults& avx2_epoch(const BenchReport& r) {
  static const EpochResults kNone;
  if (r.avx2_beside) return r.epoch_avx2;
  return r.kernel_path == "avx2+fma" ? r.epoch : kNone;
}

double ratio(double a, double b) {
  return present(a) && present(b) && b != 0 ? a / b : kMissing;
}

double gflops_of(double gflop, double ms) {
  return present(ms) && ms > 0 ? gflop / (ms * 1e-3) : kMissing;
}

double min_gemm_ratio(const BenchReport& r, bool cpu) {
  double worst = kMissing;
  for (const GemmResult& g : r.gemm) {
    const double x = cpu ? ratio(g.rlshape_gflops_cpu, g.openblas_gflops_cpu)
                         : ratio(g.rlshape_gflops[0], g.openblas_gflops[0]);
    if (present(x) && (!present(worst) || x < worst)) worst = x;
  }
  return worst;
}

bool gemm_threads_identical(const BenchReport& r) {
  for (const GemmResult& g : r.gemm) {
    if (!g.threads_identical) return false;
  }
  for (const ConvResult& c : r.conv) {
    if (!c.threads_identical) return false;
  }
  return true;
}

double active_fma_peak(const BenchReport& r, bool cpu) {
  if (r.kernel_path == "avx512")
    return cpu ? r.fma_peak_gflops_avx512_cpu : r.fma_peak_gflops_avx512[0];
  return cpu ? r.fma_peak_gflops_cpu : r.fma_peak_gflops[0];
}

// The targets for the run's path (BENCHMARKS.md), and for AVX2 beside it where the run measured it.
std::vector<Target> targets(const BenchReport& r) {
  const EpochCase* epoch_1t = find_epoch_case(r.epoch, "epoch_s_15x15_1t");
  const EpochCase* epoch_2t = find_epoch_case(r.epoch, "epoch_s_15x15_2t");
  const double epoch_speedup = epoch_1t != nullptr && epoch_2t != nullptr
                                   ? ratio(epoch_1t->seconds, epoch_2t->seconds)
                                   : kMissing;
  const double step_efficiency =
      ratio(gflops_of(r.step_gflop, r.step.step_ms[0]), active_fma_peak(r, false));
  const double step_efficiency_cpu =
      ratio(gflops_of(r.step_gflop, r.step.step_cpu_ms), active_fma_peak(r, true));
  std::vector<Target> list;
  if (r.kernel_path == "avx512") {
    list = {
        {"train_step_ms_1t", "step, shaping off <= 9 ms (1t)", r.step.step_ms[0], 9.0, true,
         r.step.step_cpu_ms},
        {"step_ratio_vs_torch_1t", "step <= 0.55x the PyTorch peer (1t)",
         ratio(r.step.step_ms[0], r.torch.step_ms[0]), 0.55, true,
         ratio(r.step.step_cpu_ms, r.torch.step_cpu_ms)},
        {"inference_ms_1t", "one-frame inference <= 0.145 ms (1t)", r.inference.ms[0], 0.145, true,
         r.inference.cpu_ms},
        {"epoch_s_15x15_1t", "one 15x15 shaped epoch <= 4.5 s (1t)",
         epoch_1t ? epoch_1t->seconds : kMissing, 4.5, true,
         epoch_1t ? epoch_1t->cpu_seconds : kMissing},
    };
  } else {
    list = {
        {"step_fma_efficiency_1t", "step >= 0.7 of the FMA peak (1t)", step_efficiency, 0.7, false,
         step_efficiency_cpu},
        {"step_ratio_vs_torch_1t", "step <= 0.5x the PyTorch peer (1t)",
         ratio(r.step.step_ms[0], r.torch.step_ms[0]), 0.5, true,
         ratio(r.step.step_cpu_ms, r.torch.step_cpu_ms)},
        {"inference_ms_1t", "one-frame inference <= 0.3 ms (1t)", r.inference.ms[0], 0.3, true,
         r.inference.cpu_ms},
        {"inference_file_f32_ms_1t", "f32 file inference <= 0.5 ms (1t)", r.inference.file_ms[0],
         0.5, true, r.inference.file_cpu_ms[0]},
        {"inference_file_int8_ms_1t", "int8 file inference <= 0.2 ms (1t)", r.inference.file_ms[1],
         0.2, true, r.inference.file_cpu_ms[1]},
    };
  }
  list.push_back({"gemm_min_ratio_vs_openblas_1t", "every step GEMM >= OpenBLAS (worst, 1t)",
                  min_gemm_ratio(r, false), 1.0, false, min_gemm_ratio(r, true)});
  list.push_back({"serve_steps_per_s", "environment steps through serve >= 20,000/s (1t)",
                  r.serve.pipe_steps_per_s, 20000, false, kMissing});
  list.push_back({"epoch_speedup_15x15_2t", "15x15 epoch at 2 threads >= 1.85x one thread",
                  epoch_speedup, 1.85, false, kMissing});
  if (r.avx2_beside) {
    list.push_back(
        {"step_fma_efficiency_avx2_1t", "avx2: step >= 0.85 of the AVX2 FMA peak (1t)",
         ratio(gflops_of(r.step_gflop, r.step.step_avx2_ms), r.fma_peak_gflops[0]), 0.85, false,
         ratio(gflops_of(r.step_gflop, r.step.step_avx2_cpu_ms), r.fma_peak_gflops_cpu)});
    list.push_back({"inference_ms_avx2_1t", "avx2: one-frame inference <= 0.3 ms (1t)",
                    r.inference_avx2.ms[0], 0.3, true, r.inference_avx2.cpu_ms});
    list.push_back({"inference_file_f32_ms_avx2_1t", "avx2: f32 file inference <= 0.5 ms (1t)",
                    r.inference_avx2.file_ms[0], 0.5, true, r.inference_avx2.file_cpu_ms[0]});
    list.push_back({"inference_file_int8_ms_avx2_1t", "avx2: int8 file inference <= 0.2 ms (1t)",
                    r.inference_avx2.file_ms[1], 0.2, true, r.inference_avx2.file_cpu_ms[1]});
  }
  return list;
}

}  // namespace rls::tools::bench
