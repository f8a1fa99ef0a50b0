#include "tools/bench/report.h"

#include <cstdio>

namespace rls::bench {
namespace {

double ratio(double a, double b) {
  return present(a) && present(b) && b != 0 ? a / b : kMissing;
}

double gflops_of(double gflop, double ms) {
  return present(ms) && ms > 0 ? gflop / (ms * 1e-3) : kMissing;
}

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

// A tiny streaming JSON writer: commas and nesting only, numbers as %.6g, NaN as null.
class Json {
 public:
  explicit Json(std::FILE* out) : out_(out) {}
  void open(char bracket) {
    comma();
    std::fputc(bracket, out_);
    first_.push_back(true);
  }
  void close(char bracket) {
    first_.pop_back();
    std::fputc(bracket, out_);
  }
  Json& key(const char* name) {
    comma();
    string_value(name);
    std::fputs(": ", out_);
    pending_value_ = true;
    return *this;
  }
  void number(double value) {
    comma();
    if (present(value)) {
      std::fprintf(out_, "%.6g", value);
    } else {
      std::fputs("null", out_);
    }
  }
  void integer(long long value) {
    comma();
    std::fprintf(out_, "%lld", value);
  }
  void boolean(bool value) {
    comma();
    std::fputs(value ? "true" : "false", out_);
  }
  void null() {
    comma();
    std::fputs("null", out_);
  }
  void string(const std::string& value) {
    comma();
    string_value(value.c_str());
  }

 private:
  void comma() {
    if (pending_value_) {
      pending_value_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) std::fputs(", ", out_);
      first_.back() = false;
    }
  }
  void string_value(const char* s) {
    std::fputc('"', out_);
    for (; *s != '\0'; ++s) {
      const unsigned char c = static_cast<unsigned char>(*s);
      if (c == '"' || c == '\\') {
        std::fputc('\\', out_);
        std::fputc(c, out_);
      } else if (c < 0x20) {
        std::fprintf(out_, "\\u%04x", c);
      } else {
        std::fputc(c, out_);
      }
    }
    std::fputc('"', out_);
  }
  std::FILE* out_;
  std::vector<bool> first_;
  bool pending_value_ = false;
};

}  // namespace

std::vector<Target> targets(const BenchReport& r) {
  const double step_gflops_1t = gflops_of(r.step_gflop, r.step.step_ms[0]);
  const double step_gflops_cpu = gflops_of(r.step_gflop, r.step.step_cpu_ms);
  return {
      {"gemm_min_ratio_vs_openblas_1t", "every GEMM >= OpenBLAS (worst rlshape/OpenBLAS, 1t)",
       min_gemm_ratio(r, false), 1.0, false, min_gemm_ratio(r, true)},
      {"step_ratio_vs_torch_1t", "step <= 0.75x PyTorch (1t)",
       ratio(r.step.step_ms[0], r.torch.step_ms[0]), 0.75, true,
       ratio(r.step.step_cpu_ms, r.torch.step_cpu_ms)},
      {"step_shaping_ratio_vs_torch_1t", "step with shaping <= 0.45x PyTorch (1t)",
       ratio(r.step.step_shaping_ms[0], r.torch.step_shaping_ms[0]), 0.45, true,
       ratio(r.step.step_shaping_cpu_ms, r.torch.step_shaping_cpu_ms)},
      {"step_fma_efficiency_1t", "step >= 80% of FMA peak (1t)",
       ratio(step_gflops_1t, r.fma_peak_gflops[0]), 0.80, false,
       ratio(step_gflops_cpu, r.fma_peak_gflops_cpu)},
      {"step_speedup_2t", "2 threads >= 1.8x one thread",
       ratio(r.step.step_ms[0], r.step.step_ms[1]), 1.8, false, kMissing},
      {"inference_ms_1t", "one-frame inference < 0.3 ms (1t)", r.inference.ms[0], 0.3, true,
       r.inference.cpu_ms},
  };
}

void print_report(const BenchReport& r) {
  std::printf("rlshape-bench: kernel path %s, %s, %d hardware threads\n", r.kernel_path.c_str(),
              r.cpu.c_str(), r.hardware_threads);
  std::printf(
      "load average (1 min) %s at start, %s at end; medians of %d samples after %d warm-up\n",
      fixed(r.load_start, 0, 2).c_str(), fixed(r.load_end, 0, 2).c_str(), r.timing.repeats,
      r.timing.warmup);
  std::printf("OpenBLAS: %s\n", r.openblas.empty() ? "not linked (n.a.)" : r.openblas.c_str());
  std::printf("PyTorch:  %s\n\n", r.torch.ran ? ("torch " + r.torch.version).c_str()
                                              : ("n.a. (" + r.torch.skipped + ")").c_str());

  std::printf("FMA peak GFLOP/s     1t %s   2t %s   (1t over CPU time %s)\n\n",
              fixed(r.fma_peak_gflops[0], 7, 1).c_str(), fixed(r.fma_peak_gflops[1], 7, 1).c_str(),
              fixed(r.fma_peak_gflops_cpu, 0, 1).c_str());

  if (!r.gemm.empty()) {
    std::printf("GEMMs of the step (batch 32), GFLOP/s    [op: N/T of A,B]\n");
    std::printf("%-10s %6s %5s %6s %2s %7s | %8s %8s %6s | %8s %8s %6s | %8s %8s %6s | %s\n",
                "gemm", "m", "n", "k", "op", "MFLOP", "rls 1t", "blas 1t", "ratio", "rls 2t",
                "blas 2t", "ratio", "rls cpu", "blas cpu", "ratio", "2t==1t");
    for (const GemmResult& g : r.gemm) {
      const kernels::GemmShape& s = g.gemm.shape;
      std::printf(
          "%-10s %6d %5d %6d %c%c %7.1f | %s %s %s | %s %s %s | %s %s %s | %s\n", g.gemm.name, s.m,
          s.n, s.k, s.trans_a ? 'T' : 'N', s.trans_b ? 'T' : 'N', g.gemm.gflop() * 1e3,
          fixed(g.rlshape_gflops[0], 8, 1).c_str(), fixed(g.openblas_gflops[0], 8, 1).c_str(),
          fixed(ratio(g.rlshape_gflops[0], g.openblas_gflops[0]), 6, 2).c_str(),
          fixed(g.rlshape_gflops[1], 8, 1).c_str(), fixed(g.openblas_gflops[1], 8, 1).c_str(),
          fixed(ratio(g.rlshape_gflops[1], g.openblas_gflops[1]), 6, 2).c_str(),
          fixed(g.rlshape_gflops_cpu, 8, 1).c_str(), fixed(g.openblas_gflops_cpu, 8, 1).c_str(),
          fixed(ratio(g.rlshape_gflops_cpu, g.openblas_gflops_cpu), 6, 2).c_str(),
          g.threads_identical ? "yes" : "NO");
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
  std::printf("%-22s %s GFLOP/s, %s of the FMA peak over CPU time\n", "step off, 1t CPU time",
              fixed(gflops_of(r.step_gflop, r.step.step_cpu_ms), 8, 1).c_str(),
              fixed(ratio(gflops_of(r.step_gflop, r.step.step_cpu_ms), r.fma_peak_gflops_cpu), 0, 3)
                  .c_str());
  const double gflops_1t = gflops_of(r.step_gflop, r.step.step_ms[0]);
  const double gflops_2t = gflops_of(r.step_gflop, r.step.step_ms[1]);
  std::printf("%-22s %s %s  GFLOP/s; of FMA peak %s %s\n", "step throughput",
              fixed(gflops_1t, 8, 1).c_str(), fixed(gflops_2t, 8, 1).c_str(),
              fixed(ratio(gflops_1t, r.fma_peak_gflops[0]), 6, 3).c_str(),
              fixed(ratio(gflops_2t, r.fma_peak_gflops[1]), 6, 3).c_str());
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
  std::printf("\n\nTargets (issue 8)\n");
  for (const Target& t : targets(r)) {
    std::printf("  %-54s %s  %-12s (CPU time: %s)\n", t.what, fixed(t.value, 8, 3).c_str(),
                !t.measured() ? "not measured" : (t.met() ? "met" : "MISSED"),
                fixed(t.value_cpu, 0, 3).c_str());
  }
}

bool write_json(const BenchReport& r, const std::string& path) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "rlshape-bench: cannot write %s\n", path.c_str());
    return false;
  }
  Json j(out);
  j.open('{');
  j.key("bench").string("rlshape-bench");
  j.key("command").string(r.command);
  j.key("cases").string(r.cases);
  j.key("kernel_path").string(r.kernel_path);
  j.key("cpu").string(r.cpu);
  j.key("hardware_threads").integer(r.hardware_threads);
  j.key("threads");
  j.open('[');
  j.integer(1);
  j.integer(2);
  j.close(']');
  j.key("load_1m_start").number(r.load_start);
  j.key("load_1m_end").number(r.load_end);
  j.key("repeats").integer(r.timing.repeats);
  j.key("warmup").integer(r.timing.warmup);
  j.key("statistic").string("median");
  if (r.openblas.empty()) {
    j.key("openblas").null();
  } else {
    j.key("openblas").string(r.openblas);
  }
  if (r.torch.ran) {
    j.key("torch_version").string(r.torch.version);
  } else {
    j.key("torch_version").null();
  }
  j.key("torch_skipped").string(r.torch.skipped);

  j.key("fma_peak_gflops_1t").number(r.fma_peak_gflops[0]);
  j.key("fma_peak_gflops_2t").number(r.fma_peak_gflops[1]);
  j.key("fma_peak_gflops_cpu_1t").number(r.fma_peak_gflops_cpu);
  j.key("step_gflop").number(r.step_gflop);
  j.key("forward_gflop").number(r.forward_gflop);
  j.key("train_step_ms_1t").number(r.step.step_ms[0]);
  j.key("train_step_ms_2t").number(r.step.step_ms[1]);
  j.key("train_step_shaping_ms_1t").number(r.step.step_shaping_ms[0]);
  j.key("train_step_shaping_ms_2t").number(r.step.step_shaping_ms[1]);
  j.key("torch_step_ms_1t").number(r.torch.step_ms[0]);
  j.key("torch_step_ms_2t").number(r.torch.step_ms[1]);
  j.key("torch_step_shaping_ms_1t").number(r.torch.step_shaping_ms[0]);
  j.key("torch_step_shaping_ms_2t").number(r.torch.step_shaping_ms[1]);
  j.key("inference_ms_1t").number(r.inference.ms[0]);
  j.key("inference_ms_2t").number(r.inference.ms[1]);
  j.key("train_step_cpu_ms_1t").number(r.step.step_cpu_ms);
  j.key("torch_step_cpu_ms_1t").number(r.torch.step_cpu_ms);
  j.key("torch_step_shaping_cpu_ms_1t").number(r.torch.step_shaping_cpu_ms);
  j.key("train_step_shaping_cpu_ms_1t").number(r.step.step_shaping_cpu_ms);
  j.key("inference_cpu_ms_1t").number(r.inference.cpu_ms);
  j.key("inference_file_f32_ms_1t").number(r.inference.file_ms[0]);
  j.key("inference_file_int8_ms_1t").number(r.inference.file_ms[1]);
  j.key("inference_file_f32_cpu_ms_1t").number(r.inference.file_cpu_ms[0]);
  j.key("inference_file_int8_cpu_ms_1t").number(r.inference.file_cpu_ms[1]);
  const double gflops_1t = gflops_of(r.step_gflop, r.step.step_ms[0]);
  const double gflops_2t = gflops_of(r.step_gflop, r.step.step_ms[1]);
  j.key("train_step_gflops_1t").number(gflops_1t);
  j.key("train_step_gflops_2t").number(gflops_2t);
  j.key("step_fma_efficiency_1t").number(ratio(gflops_1t, r.fma_peak_gflops[0]));
  j.key("step_fma_efficiency_2t").number(ratio(gflops_2t, r.fma_peak_gflops[1]));
  j.key("step_speedup_2t").number(ratio(r.step.step_ms[0], r.step.step_ms[1]));
  j.key("step_ratio_vs_torch_1t").number(ratio(r.step.step_ms[0], r.torch.step_ms[0]));
  j.key("step_shaping_ratio_vs_torch_1t")
      .number(ratio(r.step.step_shaping_ms[0], r.torch.step_shaping_ms[0]));
  j.key("step_breakdown_ms");
  j.open('{');
  for (int t = 0; t < 2; ++t) {
    j.key(t == 0 ? "1t" : "2t");
    j.open('{');
    j.key("target_forward").number(r.step.breakdown[t].target_forward);
    j.key("online_forward").number(r.step.breakdown[t].online_forward);
    j.key("backward").number(r.step.breakdown[t].backward);
    j.key("optimiser").number(r.step.breakdown[t].optimiser);
    j.close('}');
  }
  j.close('}');

  j.key("deterministic_across_threads");
  if (r.step.checked) {
    j.boolean(r.step.deterministic && gemm_threads_identical(r) &&
              (!present(r.inference.ms[0]) || r.inference.threads_identical));
  } else {
    j.null();
  }
  j.key("determinism_steps").integer(r.step.determinism_steps);

  j.key("gemm");
  j.open('[');
  for (const GemmResult& g : r.gemm) {
    const kernels::GemmShape& s = g.gemm.shape;
    char shape[96];
    std::snprintf(shape, sizeof(shape), "%dx%dx%d %c%c", s.m, s.n, s.k, s.trans_a ? 'T' : 'N',
                  s.trans_b ? 'T' : 'N');
    j.open('{');
    j.key("name").string(g.gemm.name);
    j.key("shape").string(shape);
    j.key("role").string(gemm_role_name(g.gemm.role));
    j.key("m").integer(s.m);
    j.key("n").integer(s.n);
    j.key("k").integer(s.k);
    j.key("trans_a").boolean(s.trans_a);
    j.key("trans_b").boolean(s.trans_b);
    j.key("per_step").integer(g.gemm.per_step);
    j.key("gflop").number(g.gemm.gflop());
    j.key("rlshape_gflops").number(g.rlshape_gflops[0]);
    j.key("openblas_gflops").number(g.openblas_gflops[0]);
    j.key("rlshape_gflops_2t").number(g.rlshape_gflops[1]);
    j.key("openblas_gflops_2t").number(g.openblas_gflops[1]);
    j.key("ratio_vs_openblas").number(ratio(g.rlshape_gflops[0], g.openblas_gflops[0]));
    j.key("rlshape_gflops_cpu").number(g.rlshape_gflops_cpu);
    j.key("openblas_gflops_cpu").number(g.openblas_gflops_cpu);
    j.key("rlshape_ms").number(g.rlshape_ms[0]);
    j.key("rlshape_ms_2t").number(g.rlshape_ms[1]);
    j.key("fma_efficiency").number(ratio(g.rlshape_gflops[0], r.fma_peak_gflops[0]));
    j.key("threads_identical").boolean(g.threads_identical);
    j.key("rel_diff_vs_openblas").number(g.rel_diff_vs_openblas);
    j.close('}');
  }
  j.close(']');

  j.key("conv");
  j.open('[');
  for (const ConvResult& c : r.conv) {
    j.open('{');
    j.key("name").string(c.name);
    j.key("gflop").number(c.gflop);
    j.key("ms_1t").number(c.ms[0]);
    j.key("ms_2t").number(c.ms[1]);
    j.key("gflops_1t").number(c.gflops[0]);
    j.key("gflops_2t").number(c.gflops[1]);
    j.key("threads_identical").boolean(c.threads_identical);
    j.close('}');
  }
  j.close(']');

  j.key("targets");
  j.open('{');
  for (const Target& t : targets(r)) {
    j.key(t.key);
    j.open('{');
    j.key("value").number(t.value);
    j.key("bound").number(t.bound);
    j.key("at_most").boolean(t.at_most);
    j.key("value_cpu").number(t.value_cpu);
    j.key("met");
    if (t.measured()) {
      j.boolean(t.met());
    } else {
      j.null();
    }
    j.close('}');
  }
  j.close('}');
  j.close('}');
  std::fputc('\n', out);
  const bool ok = std::fclose(out) == 0;
  if (!ok) std::fprintf(stderr, "rlshape-bench: error writing %s\n", path.c_str());
  return ok;
}

}  // namespace rls::bench
