// The report as JSON: every figure of the run, the targets with their bounds (see BENCHMARKS.md).
#include <cstdio>

#include "kernels/kernel_table.h"
#include "tools/bench/json_writer.h"
#include "tools/bench/report.h"

namespace rls::bench {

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
  // Which code serves each kernel entry on this run, e.g. "gemv": "avx2+fma".
  j.key("kernel_table");
  j.open('{');
  kernels::KernelEntryInfo entries[kernels::kKernelEntryCount];
  kernels::kernel_table_entries(kernels::kernel_table(), entries);
  for (const kernels::KernelEntryInfo& e : entries)
    j.key(e.name).string(e.isa);
  j.close('}');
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
    j.key("openblas_coretype").null();
  } else {
    j.key("openblas").string(r.openblas);
    j.key("openblas_coretype").string(r.openblas_coretype);
  }
  j.key("openblas_env").string(r.openblas_env);
  if (r.torch.ran) {
    j.key("torch_version").string(r.torch.version);
  } else {
    j.key("torch_version").null();
  }
  j.key("torch_skipped").string(r.torch.skipped);
  j.key("torch_pinned_cpu").integer(r.torch.pinned_cpu);

  j.key("fma_peak_gflops_1t").number(r.fma_peak_gflops[0]);
  j.key("fma_peak_gflops_2t").number(r.fma_peak_gflops[1]);
  j.key("fma_peak_gflops_cpu_1t").number(r.fma_peak_gflops_cpu);
  j.key("fma_peak_gflops_avx512_1t").number(r.fma_peak_gflops_avx512[0]);
  j.key("fma_peak_gflops_avx512_2t").number(r.fma_peak_gflops_avx512[1]);
  j.key("fma_peak_gflops_avx512_cpu_1t").number(r.fma_peak_gflops_avx512_cpu);
  j.key("step_gflop").number(r.step_gflop);
  j.key("forward_gflop").number(r.forward_gflop);
  j.key("train_step_ms_1t").number(r.step.step_ms[0]);
  j.key("train_step_ms_2t").number(r.step.step_ms[1]);
  j.key("train_step_shaping_ms_1t").number(r.step.step_shaping_ms[0]);
  j.key("train_step_shaping_ms_2t").number(r.step.step_shaping_ms[1]);
  j.key("train_step_ms_avx2_1t").number(r.step.step_avx2_ms);
  j.key("train_step_cpu_ms_avx2_1t").number(r.step.step_avx2_cpu_ms);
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
  // Against the peak of the active path's vectors (AVX-512 on the avx512 path).
  const bool wide = r.kernel_path == "avx512";
  j.key("step_fma_efficiency_1t").number(ratio(gflops_1t, active_fma_peak(r, false)));
  j.key("step_fma_efficiency_2t")
      .number(ratio(gflops_2t, wide ? r.fma_peak_gflops_avx512[1] : r.fma_peak_gflops[1]));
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

  // The epoch case: every key present, null when the case did not run.
  for (const char* key :
       {"epoch_s_5x5_1t", "epoch_s_15x15_1t", "epoch_s_15x15_2t", "epoch_s_15x15_eps01_1t"}) {
    const EpochCase* c = find_epoch_case(r.epoch, key);
    j.key(key).number(c != nullptr ? c->seconds : kMissing);
  }
  {
    const EpochCase* one = find_epoch_case(r.epoch, "epoch_s_15x15_1t");
    const EpochCase* two = find_epoch_case(r.epoch, "epoch_s_15x15_2t");
    j.key("epoch_speedup_15x15_2t")
        .number(one != nullptr && two != nullptr ? ratio(one->seconds, two->seconds) : kMissing);
  }
  // The AVX2+FMA path's figures under their own keys on every x86 machine: the run's own on an
  // AVX2-only CPU, those taken beside AVX-512 on another.
  {
    const InferenceResults& inference = avx2_inference(r);
    const EpochResults& epoch = avx2_epoch(r);
    j.key("inference_ms_avx2_1t").number(inference.ms[0]);
    j.key("inference_file_f32_ms_avx2_1t").number(inference.file_ms[0]);
    j.key("inference_file_int8_ms_avx2_1t").number(inference.file_ms[1]);
    const EpochCase* one = find_epoch_case(epoch, "epoch_s_15x15_1t");
    const EpochCase* two = find_epoch_case(epoch, "epoch_s_15x15_2t");
    j.key("epoch_s_15x15_avx2_1t").number(one != nullptr ? one->seconds : kMissing);
    j.key("epoch_s_15x15_avx2_2t").number(two != nullptr ? two->seconds : kMissing);
  }
  j.key("epoch_steps").integer(r.epoch.options.steps);
  j.key("epoch_warmup_epochs").integer(r.epoch.options.warmup_epochs);
  j.key("epoch_repeats").integer(r.epoch.options.repeats);
  j.key("epoch_threads_identical");
  if (r.epoch.checked) {
    j.boolean(r.epoch.threads_identical);
  } else {
    j.null();
  }
  j.key("epoch");
  j.open('[');
  for (const EpochCase& c : r.epoch.cases) {
    j.open('{');
    j.key("key").string(c.key);
    j.key("grid").integer(c.grid);
    j.key("threads").integer(c.threads);
    j.key("seconds").number(c.seconds);
    j.key("cpu_seconds").number(c.cpu_seconds);
    j.key("epsilon_start").number(c.epsilon_start);
    j.key("epsilon_end").number(c.epsilon_end);
    j.key("grad_steps").integer(c.grad_steps);
    j.key("target_updates").integer(c.target_updates);
    j.key("test_success").boolean(c.test_success);
    j.key("repeats_identical").boolean(c.repeats_identical);
    j.close('}');
  }
  j.close(']');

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
    j.key("fma_efficiency").number(ratio(g.rlshape_gflops[0], active_fma_peak(r, false)));
    j.key("threads_identical").boolean(g.threads_identical);
    j.key("rel_diff_vs_openblas").number(g.rel_diff_vs_openblas);
    j.key("rlshape_gflops_avx2").number(g.avx2_gflops);
    j.key("rel_diff_avx2_vs_active").number(g.avx2_rel_diff);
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
