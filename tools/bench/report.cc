#include "tools/bench/report.h"

#include <cstdio>

namespace rls::bench {
namespace {

// "%8.2f" or "n.a." padded to the same width.
std::string fixed(double value, int width, int precision) {
  char buffer[64];
  if (present(value)) {
    std::snprintf(buffer, sizeof(buffer), "%*.*f", width, precision, value);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%*s", width, "n.a.");
  }
  return buffer;
}

}  // namespace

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
        {"train_step_ms_1t", "step, shaping off <= 10 ms (1t)", r.step.step_ms[0], 10.0, true,
         r.step.step_cpu_ms},
        {"inference_ms_1t", "one-frame inference <= 0.145 ms (1t)", r.inference.ms[0], 0.145, true,
         r.inference.cpu_ms},
        {"epoch_s_15x15_1t", "one 15x15 shaped epoch <= 6.2 s (1t)",
         epoch_1t ? epoch_1t->seconds : kMissing, 6.2, true,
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
  list.push_back({"epoch_speedup_15x15_2t", "15x15 epoch at 2 threads >= 1.8x one thread",
                  epoch_speedup, 1.8, false, kMissing});
  if (r.avx2_beside) {
    list.push_back({"inference_ms_avx2_1t", "avx2: one-frame inference <= 0.3 ms (1t)",
                    r.inference_avx2.ms[0], 0.3, true, r.inference_avx2.cpu_ms});
    list.push_back({"inference_file_f32_ms_avx2_1t", "avx2: f32 file inference <= 0.5 ms (1t)",
                    r.inference_avx2.file_ms[0], 0.5, true, r.inference_avx2.file_cpu_ms[0]});
    list.push_back({"inference_file_int8_ms_avx2_1t", "avx2: int8 file inference <= 0.2 ms (1t)",
                    r.inference_avx2.file_ms[1], 0.2, true, r.inference_avx2.file_cpu_ms[1]});
  }
  return list;
}

void print_report(const BenchReport& r) {
  std::printf("rlshape-bench: kernel path %s, %s, %d hardware threads\nkernel table %s\n",
              r.kernel_path.c_str(), r.cpu.c_str(), r.hardware_threads, r.kernel_table.c_str());
  std::printf(
      "load average (1 min) %s at start, %s at end; medians of %d samples after %d warm-up\n",
      fixed(r.load_start, 0, 2).c_str(), fixed(r.load_end, 0, 2).c_str(), r.timing.repeats,
      r.timing.warmup);
  std::printf("OpenBLAS: %s\n", r.openblas.empty() ? "not linked (n.a.)" : r.openblas.c_str());
  if (!r.openblas.empty()) {
    std::printf("          core type %s; OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE %s\n",
                r.openblas_coretype.c_str(), r.openblas_env.c_str());
  }
  std::printf("PyTorch:  %s\n", r.torch.ran ? ("torch " + r.torch.version).c_str()
                                            : ("n.a. (" + r.torch.skipped + ")").c_str());
  if (r.torch.ran) {
    std::printf(
        "          OPENBLAS_CORETYPE/L2_SIZE unset, OPENBLAS_NUM_THREADS=1, malloc never trims; "
        "1t pinned to CPU %d\n",
        r.torch.pinned_cpu);
  }
  std::printf("\n");

  std::printf("FMA peak GFLOP/s  AVX2/vector 1t %s  2t %s  (1t CPU time %s)\n",
              fixed(r.fma_peak_gflops[0], 7, 1).c_str(), fixed(r.fma_peak_gflops[1], 7, 1).c_str(),
              fixed(r.fma_peak_gflops_cpu, 0, 1).c_str());
  std::printf("                  AVX-512     1t %s  2t %s  (1t CPU time %s)\n\n",
              fixed(r.fma_peak_gflops_avx512[0], 7, 1).c_str(),
              fixed(r.fma_peak_gflops_avx512[1], 7, 1).c_str(),
              fixed(r.fma_peak_gflops_avx512_cpu, 0, 1).c_str());

  if (!r.gemm.empty()) {
    std::printf("GEMMs of the step (batch 32), GFLOP/s    [op: N/T of A,B]\n");
    std::printf("%-10s %6s %5s %6s %2s %7s | %8s %8s %6s | %8s %8s %6s | %8s %8s %6s | %8s | %s\n",
                "gemm", "m", "n", "k", "op", "MFLOP", "rls 1t", "blas 1t", "ratio", "rls 2t",
                "blas 2t", "ratio", "rls cpu", "blas cpu", "ratio", "avx2 1t", "2t==1t");
    for (const GemmResult& g : r.gemm) {
      const kernels::GemmShape& s = g.gemm.shape;
      std::printf(
          "%-10s %6d %5d %6d %c%c %7.1f | %s %s %s | %s %s %s | %s %s %s | %s | %s\n", g.gemm.name,
          s.m, s.n, s.k, s.trans_a ? 'T' : 'N', s.trans_b ? 'T' : 'N', g.gemm.gflop() * 1e3,
          fixed(g.rlshape_gflops[0], 8, 1).c_str(), fixed(g.openblas_gflops[0], 8, 1).c_str(),
          fixed(ratio(g.rlshape_gflops[0], g.openblas_gflops[0]), 6, 2).c_str(),
          fixed(g.rlshape_gflops[1], 8, 1).c_str(), fixed(g.openblas_gflops[1], 8, 1).c_str(),
          fixed(ratio(g.rlshape_gflops[1], g.openblas_gflops[1]), 6, 2).c_str(),
          fixed(g.rlshape_gflops_cpu, 8, 1).c_str(), fixed(g.openblas_gflops_cpu, 8, 1).c_str(),
          fixed(ratio(g.rlshape_gflops_cpu, g.openblas_gflops_cpu), 6, 2).c_str(),
          fixed(g.avx2_gflops, 8, 1).c_str(), g.threads_identical ? "yes" : "NO");
    }
    std::printf("\n");
  }
  if (!r.conv.empty()) {
    std::printf("Convolution kernels as the network calls them (im2col/col2im included)\n");
    std::printf("%-22s %7s | %8s %8s | %8s %8s | %7s | %s\n", "kernel", "MFLOP", "ms 1t", "GFLOP/s",
                "ms 2t", "GFLOP/s", "speedup", "2t==1t");
    for (const ConvResult& c : r.conv) {
      std::printf("%-22s %7.1f | %s %s | %s %s | %s | %s\n", c.name, c.gflop * 1e3,
                  fixed(c.ms[0], 8, 3).c_str(), fixed(c.gflops[0], 8, 1).c_str(),
                  fixed(c.ms[1], 8, 3).c_str(), fixed(c.gflops[1], 8, 1).c_str(),
                  fixed(ratio(c.ms[0], c.ms[1]), 7, 2).c_str(), c.threads_identical ? "yes" : "NO");
    }
    std::printf("\n");
  }

  std::printf("Training step (batch 32, %.3f GFLOP of GEMMs), ms\n", r.step_gflop);
  std::printf("%-22s %8s %8s %8s | %8s %8s | %8s\n", "", "rls 1t", "rls 2t", "speedup", "torch 1t",
              "torch 2t", "rls/torch 1t");
  std::printf("%-22s %s %s %s | %s %s | %s\n", "step, shaping off",
              fixed(r.step.step_ms[0], 8, 2).c_str(), fixed(r.step.step_ms[1], 8, 2).c_str(),
              fixed(ratio(r.step.step_ms[0], r.step.step_ms[1]), 8, 2).c_str(),
              fixed(r.torch.step_ms[0], 8, 2).c_str(), fixed(r.torch.step_ms[1], 8, 2).c_str(),
              fixed(ratio(r.step.step_ms[0], r.torch.step_ms[0]), 8, 3).c_str());
  std::printf("%-22s %s %s %s | %s %s | %s\n", "step, shaping on",
              fixed(r.step.step_shaping_ms[0], 8, 2).c_str(),
              fixed(r.step.step_shaping_ms[1], 8, 2).c_str(),
              fixed(ratio(r.step.step_shaping_ms[0], r.step.step_shaping_ms[1]), 8, 2).c_str(),
              fixed(r.torch.step_shaping_ms[0], 8, 2).c_str(),
              fixed(r.torch.step_shaping_ms[1], 8, 2).c_str(),
              fixed(ratio(r.step.step_shaping_ms[0], r.torch.step_shaping_ms[0]), 8, 3).c_str());
  std::printf("%-22s %s %8s %8s | %s %8s | %s\n", "step off, 1t CPU time",
              fixed(r.step.step_cpu_ms, 8, 2).c_str(), "", "",
              fixed(r.torch.step_cpu_ms, 8, 2).c_str(), "",
              fixed(ratio(r.step.step_cpu_ms, r.torch.step_cpu_ms), 8, 3).c_str());
  std::printf("%-22s %s %8s %8s | %s %8s | %s\n", "step on, 1t CPU time",
              fixed(r.step.step_shaping_cpu_ms, 8, 2).c_str(), "", "",
              fixed(r.torch.step_shaping_cpu_ms, 8, 2).c_str(), "",
              fixed(ratio(r.step.step_shaping_cpu_ms, r.torch.step_shaping_cpu_ms), 8, 3).c_str());
  std::printf("%-22s %s %8s %8s   (CPU time %s)\n", "step off, avx2+fma 1t",
              fixed(r.step.step_avx2_ms, 8, 2).c_str(), "", "",
              fixed(r.step.step_avx2_cpu_ms, 0, 2).c_str());
  std::printf(
      "%-22s %s GFLOP/s, %s of the %s FMA peak over CPU time\n", "step off, 1t CPU time",
      fixed(gflops_of(r.step_gflop, r.step.step_cpu_ms), 8, 1).c_str(),
      fixed(ratio(gflops_of(r.step_gflop, r.step.step_cpu_ms), active_fma_peak(r, true)), 0, 3)
          .c_str(),
      r.kernel_path.c_str());
  const double gflops_1t = gflops_of(r.step_gflop, r.step.step_ms[0]);
  const double gflops_2t = gflops_of(r.step_gflop, r.step.step_ms[1]);
  std::printf("%-22s %s %s  GFLOP/s; of FMA peak %s %s\n", "step throughput",
              fixed(gflops_1t, 8, 1).c_str(), fixed(gflops_2t, 8, 1).c_str(),
              fixed(ratio(gflops_1t, active_fma_peak(r, false)), 6, 3).c_str(),
              fixed(ratio(gflops_2t, r.kernel_path == "avx512" ? r.fma_peak_gflops_avx512[1]
                                                               : r.fma_peak_gflops[1]),
                    6, 3)
                  .c_str());
  const char* const kParts[4] = {"  Q'(s') forward", "  Q(s) forward", "  Q backward",
                                 "  optimiser"};
  for (int part = 0; part < 4; ++part) {
    const double v[2] = {part == 0   ? r.step.breakdown[0].target_forward
                         : part == 1 ? r.step.breakdown[0].online_forward
                         : part == 2 ? r.step.breakdown[0].backward
                                     : r.step.breakdown[0].optimiser,
                         part == 0   ? r.step.breakdown[1].target_forward
                         : part == 1 ? r.step.breakdown[1].online_forward
                         : part == 2 ? r.step.breakdown[1].backward
                                     : r.step.breakdown[1].optimiser};
    std::printf("%-22s %s %s %s\n", kParts[part], fixed(v[0], 8, 2).c_str(),
                fixed(v[1], 8, 2).c_str(), fixed(ratio(v[0], v[1]), 8, 2).c_str());
  }
  std::printf("%-22s %s %s %s   (1t over CPU time %s)\n", "inference, 1 frame",
              fixed(r.inference.ms[0], 8, 3).c_str(), fixed(r.inference.ms[1], 8, 3).c_str(),
              fixed(ratio(r.inference.ms[0], r.inference.ms[1]), 8, 2).c_str(),
              fixed(r.inference.cpu_ms, 0, 3).c_str());
  const char* kFiles[2] = {"  rlsw f32 file (1t)", "  rlsw int8 file (1t)"};
  for (int d = 0; d < 2; ++d) {
    std::printf("%-22s %s %8s %8s   (CPU time %s)\n", kFiles[d],
                fixed(r.inference.file_ms[d], 8, 3).c_str(), "", "",
                fixed(r.inference.file_cpu_ms[d], 0, 3).c_str());
  }
  if (!r.epoch.cases.empty()) {
    std::printf(
        "\nOne epoch of the real loop (%lld steps, shaping on, after %d warm-up epochs), s\n",
        static_cast<long long>(r.epoch.options.steps), r.epoch.options.warmup_epochs);
    std::printf("%-24s %8s %8s | %13s %10s %7s %s\n", "case", "wall", "CPU", "epsilon",
                "grad steps", "Q' upd", "test");
    for (const EpochCase& c : r.epoch.cases) {
      std::printf("%-24s %s %s | %5.3f - %5.3f %10lld %7lld %s%s\n", c.key.c_str(),
                  fixed(c.seconds, 8, 2).c_str(), fixed(c.cpu_seconds, 8, 2).c_str(),
                  static_cast<double>(c.epsilon_start), static_cast<double>(c.epsilon_end),
                  static_cast<long long>(c.grad_steps), static_cast<long long>(c.target_updates),
                  c.test_success ? "success" : "fail",
                  c.repeats_identical ? "" : "  (REPEATS DIFFER)");
    }
  }
  if (r.avx2_beside) {
    std::printf("\nThe same on the avx2+fma path (this run, beside %s)\n", r.kernel_path.c_str());
    std::printf("%-22s %s %s %s   (1t over CPU time %s)\n", "inference, 1 frame",
                fixed(r.inference_avx2.ms[0], 8, 3).c_str(),
                fixed(r.inference_avx2.ms[1], 8, 3).c_str(),
                fixed(ratio(r.inference_avx2.ms[0], r.inference_avx2.ms[1]), 8, 2).c_str(),
                fixed(r.inference_avx2.cpu_ms, 0, 3).c_str());
    for (int d = 0; d < 2; ++d) {
      std::printf("%-22s %s\n", kFiles[d], fixed(r.inference_avx2.file_ms[d], 8, 3).c_str());
    }
    for (const EpochCase& c : r.epoch_avx2.cases) {
      std::printf("%-24s %s %s s\n", c.key.c_str(), fixed(c.seconds, 8, 2).c_str(),
                  fixed(c.cpu_seconds, 8, 2).c_str());
    }
  }
  std::printf("\nDeterminism (2 threads vs 1): ");
  if (r.step.checked) {
    std::printf("weights after %d steps %s (crc %08x/%08x off, %08x/%08x on)",
                r.step.determinism_steps, r.step.deterministic ? "identical" : "DIFFER",
                r.step.weights_crc[0][0], r.step.weights_crc[0][1], r.step.weights_crc[1][0],
                r.step.weights_crc[1][1]);
  } else {
    std::printf("steps not checked");
  }
  if (!r.gemm.empty() || !r.conv.empty()) {
    std::printf("; GEMM/conv outputs %s", gemm_threads_identical(r) ? "identical" : "DIFFER");
  }
  if (present(r.inference.ms[0])) {
    std::printf("; inference %s", r.inference.threads_identical ? "identical" : "DIFFERS");
  }
  if (r.epoch.checked) {
    std::printf("; 15x15 epoch %s", r.epoch.threads_identical ? "identical" : "DIFFERS");
  }
  if (r.epoch_avx2.checked) {
    std::printf("; 15x15 epoch on avx2+fma %s",
                r.epoch_avx2.threads_identical ? "identical" : "DIFFERS");
  }
  std::printf("\n\nTargets\n");
  for (const Target& t : targets(r)) {
    std::printf("  %-54s %s  %-12s (CPU time: %s)\n", t.what, fixed(t.value, 8, 3).c_str(),
                !t.measured() ? "not measured" : (t.met() ? "met" : "MISSED"),
                fixed(t.value_cpu, 0, 3).c_str());
  }
}

}  // namespace rls::bench
