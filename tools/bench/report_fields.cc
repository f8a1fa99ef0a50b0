// The report's table of values (report_fields.h), in the JSON's order. Fields without a key are
// the text's alone; fields at kJsonOnly are the JSON's alone.
#include "tools/bench/report_fields.h"

#include <utility>

#include "kernels/kernel_table.h"

namespace rls::tools::bench {

Value as_number(double value) {
  Value v;
  v.type = Value::Type::kNumber;
  v.number = value;
  return v;
}

Value as_integer(long long value) {
  Value v;
  v.type = Value::Type::kInteger;
  v.integer = value;
  return v;
}

Value as_text(std::string value) {
  Value v;
  v.type = Value::Type::kText;
  v.text = std::move(value);
  return v;
}

Value as_flag(bool value) {
  Value v;
  v.type = Value::Type::kFlag;
  v.flag = value;
  return v;
}

Value as_null() {
  return Value{};
}

Value flag_if(bool known, bool value) {
  return known ? as_flag(value) : as_null();
}

namespace {

using L = TextLine;
using R = const BenchReport&;

double epoch_seconds(const EpochResults& epoch, const char* key) {
  const EpochCase* c = find_epoch_case(epoch, key);
  return c != nullptr ? c->seconds : kMissing;
}

double epoch_speedup(const EpochResults& epoch) {
  const EpochCase* one = find_epoch_case(epoch, "epoch_s_15x15_1t");
  const EpochCase* two = find_epoch_case(epoch, "epoch_s_15x15_2t");
  return one != nullptr && two != nullptr ? ratio(one->seconds, two->seconds) : kMissing;
}

double step_gflops(R r, int threads) {
  return gflops_of(r.step_gflop, r.step.step_ms[threads - 1]);
}

double step_gflops_cpu(R r) {
  return gflops_of(r.step_gflop, r.step.step_cpu_ms);
}

// Against the peak of the active path's vectors (AVX-512 on the avx512 path).
double fma_peak_2t(R r) {
  return r.kernel_path == "avx512" ? r.fma_peak_gflops_avx512[1] : r.fma_peak_gflops[1];
}

void write_kernel_table(R, Json& j) {
  // Which code serves each kernel entry on this run, e.g. "gemv": "avx2+fma".
  j.open('{');
  kernels::KernelEntryInfo entries[kernels::kKernelEntryCount];
  kernels::kernel_table_entries(kernels::kernel_table(), entries);
  for (const kernels::KernelEntryInfo& e : entries)
    j.key(e.name).string(e.isa);
  j.close('}');
}

void write_threads(R, Json& j) {
  j.open('[');
  j.integer(1);
  j.integer(2);
  j.close(']');
}

void write_targets(R r, Json& j) {
  j.open('{');
  for (const Target& t : targets(r)) {
    j.key(t.key);
    j.open('{');
    j.key("value").number(t.value);
    j.key("bound").number(t.bound);
    j.key("at_most").boolean(t.at_most);
    j.key("value_cpu").number(t.value_cpu);
    j.key("met");
    write_json_value(j, flag_if(t.measured(), t.met()));
    j.close('}');
  }
  j.close('}');
}

std::vector<Field> run_fields() {
  return {
      {"bench", [](R) { return as_text("rlshape-bench"); }, kJsonOnly},
      {"command", [](R r) { return as_text(r.command); }, kJsonOnly},
      {"cases", [](R r) { return as_text(r.cases); }, kJsonOnly},
      {"history", [](R r) { return as_integer(r.history); }, kJsonOnly},
      {"kernel_path", [](R r) { return as_text(r.kernel_path); }, at(L::kTitle, 0)},
      {"kernel_table", nullptr, kJsonOnly, write_kernel_table},
      {nullptr, [](R r) { return as_text(r.kernel_table); }, at(L::kKernelTable, 0)},
      {"cpu", [](R r) { return as_text(r.cpu); }, at(L::kTitle, 1)},
      {"hardware_threads", [](R r) { return as_integer(r.hardware_threads); }, at(L::kTitle, 2)},
      {"threads", nullptr, kJsonOnly, write_threads},
      {"load_1m_start", [](R r) { return as_number(r.load_start); }, at(L::kLoad, 0, 0, 2)},
      {"load_1m_end", [](R r) { return as_number(r.load_end); }, at(L::kLoad, 1, 0, 2)},
      {"repeats", [](R r) { return as_integer(r.timing.repeats); }, at(L::kLoad, 2)},
      {"warmup", [](R r) { return as_integer(r.timing.warmup); }, at(L::kLoad, 3)},
      {"statistic", [](R) { return as_text("median"); }, kJsonOnly},
      {"openblas", [](R r) { return r.openblas.empty() ? as_null() : as_text(r.openblas); },
       kJsonOnly},
      {nullptr, [](R r) { return as_text(r.openblas.empty() ? "not linked (n.a.)" : r.openblas); },
       at(L::kOpenblas, 0)},
      {"openblas_coretype",
       [](R r) { return r.openblas.empty() ? as_null() : as_text(r.openblas_coretype); },
       at(L::kOpenblasCore, 0)},
      {"openblas_env", [](R r) { return as_text(r.openblas_env); }, at(L::kOpenblasCore, 1)},
      {"torch_version", [](R r) { return r.torch.ran ? as_text(r.torch.version) : as_null(); },
       kJsonOnly},
      {"torch_skipped", [](R r) { return as_text(r.torch.skipped); }, kJsonOnly},
      {nullptr,
       [](R r) {
         return as_text(r.torch.ran ? "torch " + r.torch.version
                                    : "n.a. (" + r.torch.skipped + ")");
       },
       at(L::kTorch, 0)},
      {"torch_pinned_cpu", [](R r) { return as_integer(r.torch.pinned_cpu); },
       at(L::kTorchSetup, 0)},
  };
}

// The FMA peaks and the step's times, rlshape's and the PyTorch peer's.
std::vector<Field> step_time_fields() {
  return {
      {"fma_peak_gflops_1t", [](R r) { return as_number(r.fma_peak_gflops[0]); },
       at(L::kFmaPeak, 0, 7, 1)},
      {"fma_peak_gflops_2t", [](R r) { return as_number(r.fma_peak_gflops[1]); },
       at(L::kFmaPeak, 1, 7, 1)},
      {"fma_peak_gflops_cpu_1t", [](R r) { return as_number(r.fma_peak_gflops_cpu); },
       at(L::kFmaPeak, 2, 0, 1)},
      {"fma_peak_gflops_avx512_1t", [](R r) { return as_number(r.fma_peak_gflops_avx512[0]); },
       at(L::kFmaPeakAvx512, 0, 7, 1)},
      {"fma_peak_gflops_avx512_2t", [](R r) { return as_number(r.fma_peak_gflops_avx512[1]); },
       at(L::kFmaPeakAvx512, 1, 7, 1)},
      {"fma_peak_gflops_avx512_cpu_1t", [](R r) { return as_number(r.fma_peak_gflops_avx512_cpu); },
       at(L::kFmaPeakAvx512, 2, 0, 1)},
      {"step_gflop", [](R r) { return as_number(r.step_gflop); }, at(L::kStepHeading, 0, 0, 3)},
      {"forward_gflop", [](R r) { return as_number(r.forward_gflop); }, kJsonOnly},
      {"train_step_ms_1t", [](R r) { return as_number(r.step.step_ms[0]); },
       at(L::kStepOff, 0, 8, 2)},
      {"train_step_ms_2t", [](R r) { return as_number(r.step.step_ms[1]); },
       at(L::kStepOff, 1, 8, 2)},
      {"train_step_shaping_ms_1t", [](R r) { return as_number(r.step.step_shaping_ms[0]); },
       at(L::kStepOn, 0, 8, 2)},
      {"train_step_shaping_ms_2t", [](R r) { return as_number(r.step.step_shaping_ms[1]); },
       at(L::kStepOn, 1, 8, 2)},
      {nullptr,
       [](R r) { return as_number(ratio(r.step.step_shaping_ms[0], r.step.step_shaping_ms[1])); },
       at(L::kStepOn, 2, 8, 2)},
      {"train_step_ms_avx2_1t", [](R r) { return as_number(r.step.step_avx2_ms); },
       at(L::kStepAvx2, 0, 8, 2)},
      {"train_step_cpu_ms_avx2_1t", [](R r) { return as_number(r.step.step_avx2_cpu_ms); },
       at(L::kStepAvx2, 3, 0, 2)},
      {"torch_step_ms_1t", [](R r) { return as_number(r.torch.step_ms[0]); },
       at(L::kStepOff, 3, 8, 2)},
      {"torch_step_ms_2t", [](R r) { return as_number(r.torch.step_ms[1]); },
       at(L::kStepOff, 4, 8, 2)},
      {"torch_step_shaping_ms_1t", [](R r) { return as_number(r.torch.step_shaping_ms[0]); },
       at(L::kStepOn, 3, 8, 2)},
      {"torch_step_shaping_ms_2t", [](R r) { return as_number(r.torch.step_shaping_ms[1]); },
       at(L::kStepOn, 4, 8, 2)},
  };
}

// Inference's times, and the one-thread CPU times beside their wall-clock figures.
std::vector<Field> inference_and_cpu_fields() {
  return {
      {"inference_ms_1t", [](R r) { return as_number(r.inference.ms[0]); },
       at(L::kInference, 0, 8, 3)},
      {"inference_ms_2t", [](R r) { return as_number(r.inference.ms[1]); },
       at(L::kInference, 1, 8, 3)},
      {nullptr, [](R r) { return as_number(ratio(r.inference.ms[0], r.inference.ms[1])); },
       at(L::kInference, 2, 8, 2)},
      {"train_step_cpu_ms_1t", [](R r) { return as_number(r.step.step_cpu_ms); },
       at(L::kStepOffCpu, 0, 8, 2)},
      {"torch_step_cpu_ms_1t", [](R r) { return as_number(r.torch.step_cpu_ms); },
       at(L::kStepOffCpu, 3, 8, 2)},
      {nullptr, [](R r) { return as_number(ratio(r.step.step_cpu_ms, r.torch.step_cpu_ms)); },
       at(L::kStepOffCpu, 5, 8, 3)},
      {"torch_step_shaping_cpu_ms_1t", [](R r) { return as_number(r.torch.step_shaping_cpu_ms); },
       at(L::kStepOnCpu, 3, 8, 2)},
      {"train_step_shaping_cpu_ms_1t", [](R r) { return as_number(r.step.step_shaping_cpu_ms); },
       at(L::kStepOnCpu, 0, 8, 2)},
      {nullptr,
       [](R r) {
         return as_number(ratio(r.step.step_shaping_cpu_ms, r.torch.step_shaping_cpu_ms));
       },
       at(L::kStepOnCpu, 5, 8, 3)},
      {"inference_cpu_ms_1t", [](R r) { return as_number(r.inference.cpu_ms); },
       at(L::kInference, 3, 0, 3)},
      {"inference_file_f32_ms_1t", [](R r) { return as_number(r.inference.file_ms[0]); },
       at(L::kFileF32, 0, 8, 3)},
      {"inference_file_int8_ms_1t", [](R r) { return as_number(r.inference.file_ms[1]); },
       at(L::kFileInt8, 0, 8, 3)},
      {"inference_file_f32_cpu_ms_1t", [](R r) { return as_number(r.inference.file_cpu_ms[0]); },
       at(L::kFileF32, 3, 0, 3)},
      {"inference_file_int8_cpu_ms_1t", [](R r) { return as_number(r.inference.file_cpu_ms[1]); },
       at(L::kFileInt8, 3, 0, 3)},
  };
}

// The step's throughput against the FMA peak, and its ratios.
std::vector<Field> throughput_fields() {
  return {
      {nullptr, [](R r) { return as_number(step_gflops_cpu(r)); },
       at(L::kStepCpuThroughput, 0, 8, 1)},
      {nullptr, [](R r) { return as_number(ratio(step_gflops_cpu(r), active_fma_peak(r, true))); },
       at(L::kStepCpuThroughput, 1, 0, 3)},
      {nullptr, [](R r) { return as_text(r.kernel_path); }, at(L::kStepCpuThroughput, 2)},
      {"train_step_gflops_1t", [](R r) { return as_number(step_gflops(r, 1)); },
       at(L::kStepThroughput, 0, 8, 1)},
      {"train_step_gflops_2t", [](R r) { return as_number(step_gflops(r, 2)); },
       at(L::kStepThroughput, 1, 8, 1)},
      {"step_fma_efficiency_1t",
       [](R r) { return as_number(ratio(step_gflops(r, 1), active_fma_peak(r, false))); },
       at(L::kStepThroughput, 2, 6, 3)},
      {"step_fma_efficiency_2t",
       [](R r) { return as_number(ratio(step_gflops(r, 2), fma_peak_2t(r))); },
       at(L::kStepThroughput, 3, 6, 3)},
      {"step_speedup_2t",
       [](R r) { return as_number(ratio(r.step.step_ms[0], r.step.step_ms[1])); },
       at(L::kStepOff, 2, 8, 2)},
      {"step_ratio_vs_torch_1t",
       [](R r) { return as_number(ratio(r.step.step_ms[0], r.torch.step_ms[0])); },
       at(L::kStepOff, 5, 8, 3)},
      {"step_shaping_ratio_vs_torch_1t",
       [](R r) { return as_number(ratio(r.step.step_shaping_ms[0], r.torch.step_shaping_ms[0])); },
       at(L::kStepOn, 5, 8, 3)},
  };
}

// The step's parts, one and two threads: a JSON object per thread count, a text row per part.
std::vector<Field> breakdown_fields() {
  return {
      {"step_breakdown_ms.1t.target_forward",
       [](R r) { return as_number(r.step.breakdown[0].target_forward); },
       at(L::kTargetForward, 0, 8, 2)},
      {"step_breakdown_ms.1t.online_forward",
       [](R r) { return as_number(r.step.breakdown[0].online_forward); },
       at(L::kOnlineForward, 0, 8, 2)},
      {"step_breakdown_ms.1t.backward", [](R r) { return as_number(r.step.breakdown[0].backward); },
       at(L::kBackward, 0, 8, 2)},
      {"step_breakdown_ms.1t.optimiser",
       [](R r) { return as_number(r.step.breakdown[0].optimiser); }, at(L::kOptimiser, 0, 8, 2)},
      {"step_breakdown_ms.2t.target_forward",
       [](R r) { return as_number(r.step.breakdown[1].target_forward); },
       at(L::kTargetForward, 1, 8, 2)},
      {"step_breakdown_ms.2t.online_forward",
       [](R r) { return as_number(r.step.breakdown[1].online_forward); },
       at(L::kOnlineForward, 1, 8, 2)},
      {"step_breakdown_ms.2t.backward", [](R r) { return as_number(r.step.breakdown[1].backward); },
       at(L::kBackward, 1, 8, 2)},
      {"step_breakdown_ms.2t.optimiser",
       [](R r) { return as_number(r.step.breakdown[1].optimiser); }, at(L::kOptimiser, 1, 8, 2)},
      {nullptr,
       [](R r) {
         return as_number(
             ratio(r.step.breakdown[0].target_forward, r.step.breakdown[1].target_forward));
       },
       at(L::kTargetForward, 2, 8, 2)},
      {nullptr,
       [](R r) {
         return as_number(
             ratio(r.step.breakdown[0].online_forward, r.step.breakdown[1].online_forward));
       },
       at(L::kOnlineForward, 2, 8, 2)},
      {nullptr,
       [](R r) {
         return as_number(ratio(r.step.breakdown[0].backward, r.step.breakdown[1].backward));
       },
       at(L::kBackward, 2, 8, 2)},
      {nullptr,
       [](R r) {
         return as_number(ratio(r.step.breakdown[0].optimiser, r.step.breakdown[1].optimiser));
       },
       at(L::kOptimiser, 2, 8, 2)},
  };
}

std::vector<Field> epoch_and_avx2_fields() {
  return {
      {"deterministic_across_threads",
       [](R r) {
         return flag_if(r.step.checked,
                        r.step.deterministic && gemm_threads_identical(r) &&
                            (!present(r.inference.ms[0]) || r.inference.threads_identical));
       },
       kJsonOnly},
      {"determinism_steps", [](R r) { return as_integer(r.step.determinism_steps); }, kJsonOnly},
      // Every epoch key present, null when the case did not run.
      {"epoch_s_5x5_1t", [](R r) { return as_number(epoch_seconds(r.epoch, "epoch_s_5x5_1t")); },
       kJsonOnly},
      {"epoch_s_15x15_1t",
       [](R r) { return as_number(epoch_seconds(r.epoch, "epoch_s_15x15_1t")); }, kJsonOnly},
      {"epoch_s_15x15_2t",
       [](R r) { return as_number(epoch_seconds(r.epoch, "epoch_s_15x15_2t")); }, kJsonOnly},
      {"epoch_s_15x15_eps01_1t",
       [](R r) { return as_number(epoch_seconds(r.epoch, "epoch_s_15x15_eps01_1t")); }, kJsonOnly},
      {"epoch_speedup_15x15_2t", [](R r) { return as_number(epoch_speedup(r.epoch)); }, kJsonOnly},
      // The AVX2+FMA path's figures under their own keys on every x86 machine: the run's own on
      // an AVX2-only CPU, those taken beside AVX-512 on another (the only case the text shows).
      {nullptr, [](R r) { return as_text(r.kernel_path); }, at(L::kAvx2Heading, 0)},
      {"inference_ms_avx2_1t", [](R r) { return as_number(avx2_inference(r).ms[0]); },
       at(L::kAvx2Inference, 0, 8, 3)},
      {nullptr, [](R r) { return as_number(r.inference_avx2.ms[1]); },
       at(L::kAvx2Inference, 1, 8, 3)},
      {nullptr,
       [](R r) { return as_number(ratio(r.inference_avx2.ms[0], r.inference_avx2.ms[1])); },
       at(L::kAvx2Inference, 2, 8, 2)},
      {nullptr, [](R r) { return as_number(r.inference_avx2.cpu_ms); },
       at(L::kAvx2Inference, 3, 0, 3)},
      {"inference_file_f32_ms_avx2_1t", [](R r) { return as_number(avx2_inference(r).file_ms[0]); },
       at(L::kAvx2FileF32, 0, 8, 3)},
      {"inference_file_int8_ms_avx2_1t",
       [](R r) { return as_number(avx2_inference(r).file_ms[1]); }, at(L::kAvx2FileInt8, 0, 8, 3)},
      {"epoch_s_15x15_avx2_1t",
       [](R r) { return as_number(epoch_seconds(avx2_epoch(r), "epoch_s_15x15_1t")); }, kJsonOnly},
      {"epoch_s_15x15_avx2_2t",
       [](R r) { return as_number(epoch_seconds(avx2_epoch(r), "epoch_s_15x15_2t")); }, kJsonOnly},
      {"epoch_steps", [](R r) { return as_integer(r.epoch.options.steps); },
       at(L::kEpochHeading, 0)},
      {"epoch_warmup_epochs", [](R r) { return as_integer(r.epoch.options.warmup_epochs); },
       at(L::kEpochHeading, 1)},
      {"epoch_repeats", [](R r) { return as_integer(r.epoch.options.repeats); }, kJsonOnly},
      {"epoch_threads_identical",
       [](R r) { return flag_if(r.epoch.checked, r.epoch.threads_identical); }, kJsonOnly},
      {"epoch", nullptr, kJsonOnly,
       [](R r, Json& j) { write_json_rows(r, r.epoch.cases, epoch_columns(), j); }},
      {"gemm", nullptr, kJsonOnly,
       [](R r, Json& j) { write_json_rows(r, r.gemm, gemm_columns(), j); }},
      {"conv", nullptr, kJsonOnly,
       [](R r, Json& j) { write_json_rows(r, r.conv, conv_columns(), j); }},
      // The environment through the pipe; null when the case did not run.
      {"serve_steps_per_s", [](R r) { return as_number(r.serve.pipe_steps_per_s); },
       at(L::kServe, 0, 0, 0)},
      {"serve_in_process_steps_per_s",
       [](R r) { return as_number(r.serve.in_process_steps_per_s); }, at(L::kServe, 1, 0, 0)},
      {"serve_identical", [](R r) { return flag_if(r.serve.ran, r.serve.identical); },
       flag_at(L::kServe, 2, "same rewards, terminals and frames", "DIFFERENT from in-process")},
      {"serve_steps", [](R r) { return as_integer(r.serve.options.steps); }, kJsonOnly},
      {"serve_skipped", [](R r) { return as_text(r.serve.skipped); }, kJsonOnly},
      {"targets", nullptr, kJsonOnly, write_targets},
  };
}

std::vector<Field> all_fields() {
  std::vector<Field> fields;
  for (std::vector<Field> part :
       {run_fields(), step_time_fields(), inference_and_cpu_fields(), throughput_fields(),
        breakdown_fields(), epoch_and_avx2_fields()}) {
    fields.insert(fields.end(), part.begin(), part.end());
  }
  return fields;
}

}  // namespace

const std::vector<Field>& report_fields() {
  static const std::vector<Field> fields = all_fields();
  return fields;
}

}  // namespace rls::tools::bench
