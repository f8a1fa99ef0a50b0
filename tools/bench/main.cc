// rlshape-bench: times the training step, its GEMMs, the convolution kernels, one-frame inference
// and whole epochs of the real training loop on one and two threads, the active kernel path beside
// AVX2, next to OpenBLAS sgemm (when linked) and the PyTorch peer (when /usr/bin/python3 imports
// torch), and checks that two threads give the same results. Prints a table; --json FILE writes
// every figure (see BENCHMARKS.md).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "kernels/kernel_path.h"
#include "kernels/kernel_table.h"
#include "runtime/host/thread_pool.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/conv_cases.h"
#include "tools/bench/epoch_cases.h"
#include "tools/bench/fma_peak.h"
#include "tools/bench/gemm_cases.h"
#include "tools/bench/openblas_env.h"
#include "tools/bench/openblas_sgemm.h"
#include "tools/bench/report.h"
#include "tools/bench/serve_cases.h"
#include "tools/bench/step_cases.h"
#include "tools/bench/torch_peer.h"
#include "tools/common/kernel_choice.h"

namespace rls::tools::bench {
namespace {

constexpr const char* kAllCases = "fma,gemm,conv,step,inference,epoch,serve,torch";

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: rlshape-bench [options]\n"
               "  --json FILE            write every figure as JSON\n"
               "  --cases LIST           comma list of %s (default all)\n"
               "  --repeats N            samples per case, median reported (default 15)\n"
               "  --warmup N             samples thrown away first (default 3)\n"
               "  --min-sample-ms X      a sample repeats a fast call to last X ms (default 2)\n"
               "  --fma-ms X             length of one FMA peak measurement (default 200)\n"
               "  --replay-frames N      distinct random frames in the replay (default 1024)\n"
               "  --determinism-steps N  steps compared between 1 and 2 threads (default 3)\n"
               "  --torch-anchor PATH    the PyTorch peer script (default %s;\n"
               "                         \"\" skips it)\n"
               "  --torch-python PATH    interpreter for the peer (default /usr/bin/python3)\n"
               "  --torch-steps N        timed steps per peer run (default 50)\n"
               "  --torch-warmup N       peer warm-up steps (default 10)\n"
               "  --epoch-steps S        steps of a timed epoch (default 2500)\n"
               "  --epoch-warmup N       real epochs before the timed one (default 2: epoch 3)\n"
               "  --epoch-repeats N      timed runs of that epoch from the same state (default 1)\n"
               "  --epoch-p-epochs N     P's training epochs before the warm-up (default 50)\n"
               "  --serve-sim PATH       the rlshape-sim that serves the grid in the serve case\n"
               "                         (default: the one beside rlshape-bench; none: skipped)\n"
               "  --serve-steps N        environment steps on each side of it (default 20000)\n"
               "  --history K            frames per state, conv1's channels, in the GEMM, conv,\n"
               "                         step, inference and epoch cases (1..8; default 1; the\n"
               "                         PyTorch peer and the weight-file inference stay at 1)\n"
               "  --kernels %s  kernel path (default: the best this CPU has, or\n"
               "                         RLS_KERNELS); AVX2 figures are also taken beside AVX-512\n"
               "  %s    time OpenBLAS with OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE as\n"
               "                         set (by default the bench restarts itself without them)\n",
               kAllCases, RLS_SOURCE_DIR "/tools/bench/torch_dqn_step.py", tools::kKernelChoices,
               kKeepOpenblasEnvFlag);
}

bool parse_int(const char* flag, const char* text, int low, int high, int* out) {
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || value < low || value > high) {
    std::fprintf(stderr, "rlshape-bench: %s must be an integer in %d..%d, got '%s'\n", flag, low,
                 high, text);
    return false;
  }
  *out = static_cast<int>(value);
  return true;
}

bool parse_double(const char* flag, const char* text, double low, double high, double* out) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !(value >= low && value <= high)) {
    std::fprintf(stderr, "rlshape-bench: %s must be a number in %g..%g, got '%s'\n", flag, low,
                 high, text);
    return false;
  }
  *out = value;
  return true;
}

bool has_case(const std::string& list, const char* name) {
  const std::string padded = "," + list + ",";
  return padded.find("," + std::string(name) + ",") != std::string::npos;
}

bool valid_cases(const std::string& list) {
  size_t begin = 0;
  while (begin <= list.size()) {
    size_t end = list.find(',', begin);
    if (end == std::string::npos) end = list.size();
    const std::string name = list.substr(begin, end - begin);
    if (!has_case(kAllCases, name.c_str())) {
      std::fprintf(stderr, "rlshape-bench: --cases: unknown case '%s' (allowed: %s)\n",
                   name.c_str(), kAllCases);
      return false;
    }
    begin = end + 1;
  }
  return true;
}

struct Options {
  std::string json;
  std::string cases = kAllCases;
  TimingOptions timing;
  StepOptions step;
  TorchOptions torch;
  EpochOptions epoch;
  ServeOptions serve;
  double fma_ms = 200;
  std::string kernels;  // --kernels, "" when not given
  bool has_kernels = false;
  int history = 1;  // --history K
};

// 0 on success, 2 on bad usage, 3 for --help.
int parse(int argc, char** argv, Options* o) {
  o->torch.anchor = RLS_SOURCE_DIR "/tools/bench/torch_dqn_step.py";
  o->serve.sim = sibling_sim_path();
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i];
    std::string value;
    bool has_value = false;
    const size_t eq = flag.find('=');
    if (flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      has_value = true;
    }
    if (flag == "--help" || flag == "-h") {
      usage(stdout);
      return 3;
    }
    if (flag == kKeepOpenblasEnvFlag && !has_value) continue;  // handled before main's work
    const char* const kValued[] = {
        "--json",          "--cases",        "--repeats",       "--warmup",
        "--min-sample-ms", "--fma-ms",       "--replay-frames", "--determinism-steps",
        "--torch-anchor",  "--torch-python", "--torch-steps",   "--torch-warmup",
        "--epoch-steps",   "--epoch-warmup", "--epoch-repeats", "--epoch-p-epochs",
        "--kernels",       "--history",      "--serve-sim",     "--serve-steps"};
    bool known = false;
    for (const char* name : kValued)
      known = known || flag == name;
    if (!known) {
      std::fprintf(stderr, "rlshape-bench: unknown flag '%s' (see --help)\n", flag.c_str());
      return 2;
    }
    if (!has_value) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "rlshape-bench: %s needs a value\n", flag.c_str());
        return 2;
      }
      value = argv[++i];
    }
    const char* f = flag.c_str();
    const char* v = value.c_str();
    bool ok = true;
    if (flag == "--json") {
      o->json = value;
    } else if (flag == "--cases") {
      o->cases = value == "all" ? kAllCases : value;
      ok = valid_cases(o->cases);
    } else if (flag == "--repeats") {
      ok = parse_int(f, v, 1, 100000, &o->timing.repeats);
    } else if (flag == "--warmup") {
      ok = parse_int(f, v, 0, 100000, &o->timing.warmup);
    } else if (flag == "--min-sample-ms") {
      ok = parse_double(f, v, 0, 10000, &o->timing.min_sample_ms);
    } else if (flag == "--fma-ms") {
      ok = parse_double(f, v, 1, 60000, &o->fma_ms);
    } else if (flag == "--replay-frames") {
      ok = parse_int(f, v, 2, 1000000, &o->step.replay_frames);
    } else if (flag == "--determinism-steps") {
      ok = parse_int(f, v, 0, 100000, &o->step.determinism_steps);
    } else if (flag == "--torch-anchor") {
      o->torch.anchor = value;
    } else if (flag == "--torch-python") {
      o->torch.python = value;
    } else if (flag == "--torch-steps") {
      // The peer's statistics.quantiles needs at least two samples.
      ok = parse_int(f, v, 2, 100000, &o->torch.steps);
    } else if (flag == "--torch-warmup") {
      ok = parse_int(f, v, 0, 100000, &o->torch.warmup);
    } else if (flag == "--epoch-steps") {
      int steps = 0;
      ok = parse_int(f, v, 1, 100000000, &steps);
      o->epoch.steps = steps;
    } else if (flag == "--epoch-warmup") {
      ok = parse_int(f, v, 0, 1000, &o->epoch.warmup_epochs);
    } else if (flag == "--epoch-repeats") {
      ok = parse_int(f, v, 1, 1000, &o->epoch.repeats);
    } else if (flag == "--serve-sim") {
      o->serve.sim = value;
    } else if (flag == "--serve-steps") {
      int steps = 0;
      ok = parse_int(f, v, 1, 100000000, &steps);
      o->serve.steps = steps;
    } else if (flag == "--epoch-p-epochs") {
      ok = parse_int(f, v, 1, 100000, &o->epoch.p_epochs);
    } else if (flag == "--kernels") {
      o->kernels = value;
      o->has_kernels = true;
    } else if (flag == "--history") {
      ok = parse_int(f, v, 1, models::layers::kMaxHistory, &o->history);
      o->step.history = o->history;
      o->epoch.history = o->history;
    }
    if (!ok) return 2;
  }
  return 0;
}

// What the report says of the run before any case: the command, the path, the CPU, the load.
void describe_run(int argc, char** argv, const Options& options, BenchReport* report) {
  for (int i = 0; i < argc; ++i)
    report->command += (i == 0 ? "" : " ") + std::string(argv[i]);
  report->kernel_path = kernels::kernel_path_name(kernels::active_kernel_path());
  char table_line[1024];
  kernels::kernel_table_describe(kernels::kernel_table(), table_line, sizeof table_line);
  report->kernel_table = table_line;
  report->cpu = cpu_model();
  report->hardware_threads = static_cast<int>(std::thread::hardware_concurrency());
  report->load_start = load_average_1m();
  report->openblas = openblas_available() ? openblas_config() : "";
  report->openblas_coretype = openblas_available() ? openblas_coretype() : "";
  report->openblas_env = openblas_env_note();
  report->timing = options.timing;
  report->cases = options.cases;
  const std::vector<StepGemm> gemms = step_gemms(32, 4, options.history);
  report->history = options.history;
  report->step_gflop = step_gflop(gemms);
  report->forward_gflop = forward_gflop(gemms);
  std::fprintf(stderr, "rlshape-bench: kernel path %s, cases %s\nrlshape-bench: kernel table %s\n",
               report->kernel_path.c_str(), options.cases.c_str(), report->kernel_table.c_str());
  if (openblas_available()) {
    std::fprintf(stderr, "rlshape-bench: OpenBLAS core type %s (OPENBLAS_CORETYPE/L2_SIZE %s)\n",
                 report->openblas_coretype.c_str(), report->openblas_env.c_str());
  }
}

// The inference and epoch cases, where selected, on the path in force; the labels name them in
// the progress lines.
bool run_inference_and_epoch(const Options& options, ThreadPool& pool, const char* inference_label,
                             const char* epoch_label, InferenceResults* inference,
                             EpochResults* epoch) {
  bool ok = true;
  if (has_case(options.cases, "inference")) {
    std::fprintf(stderr, "rlshape-bench: %s\n", inference_label);
    ok = run_inference_cases(options.timing, options.history, &pool, inference);
  }
  if (ok && has_case(options.cases, "epoch")) {
    std::fprintf(stderr, "rlshape-bench: %s\n", epoch_label);
    ok = run_epoch_cases(options.epoch, epoch);
  }
  return ok;
}

// The selected cases on the active path, in the order the report prints them.
bool run_cases(const Options& options, ThreadPool& pool, BenchReport* report) {
  bool ok = true;
  if (has_case(options.cases, "fma")) {
    std::fprintf(stderr, "rlshape-bench: FMA peak\n");
    report->fma_peak_gflops[0] =
        fma_peak_gflops(FmaWidth::kVector, 1, options.fma_ms, 3, &report->fma_peak_gflops_cpu);
    report->fma_peak_gflops[1] = fma_peak_gflops(FmaWidth::kVector, 2, options.fma_ms, 3, nullptr);
    report->fma_peak_gflops_avx512[0] = fma_peak_gflops(FmaWidth::kAvx512, 1, options.fma_ms, 3,
                                                        &report->fma_peak_gflops_avx512_cpu);
    report->fma_peak_gflops_avx512[1] =
        fma_peak_gflops(FmaWidth::kAvx512, 2, options.fma_ms, 3, nullptr);
  }
  if (ok && has_case(options.cases, "gemm")) {
    std::fprintf(stderr, "rlshape-bench: GEMMs\n");
    ok = run_gemm_cases(options.timing, options.history, &pool, &report->gemm);
  }
  if (ok && has_case(options.cases, "conv")) {
    std::fprintf(stderr, "rlshape-bench: convolution kernels\n");
    ok = run_conv_cases(options.timing, options.history, &pool, &report->conv);
  }
  if (ok && has_case(options.cases, "step")) {
    std::fprintf(stderr, "rlshape-bench: training step\n");
    ok = run_step_cases(options.timing, options.step, &pool, &report->step);
  }
  return ok && run_inference_and_epoch(options, pool, "inference", "epochs of the training loop",
                                       &report->inference, &report->epoch);
}

// Inference and the epoch again on AVX2 beside AVX-512 (the step and GEMM cases take their AVX2
// figures themselves), so one run shows both paths.
bool run_avx2_beside(const Options& options, ThreadPool& pool, BenchReport* report) {
  const kernels::KernelPath active = kernels::active_kernel_path();
  if (active != kernels::KernelPath::kAvx512 ||
      !kernels::kernel_path_supported(kernels::KernelPath::kAvx2Fma) ||
      !(has_case(options.cases, "inference") || has_case(options.cases, "epoch"))) {
    return true;
  }
  const kernels::PathScope avx2(kernels::KernelPath::kAvx2Fma);
  if (!avx2.status().ok()) {
    std::fprintf(stderr, "rlshape-bench: avx2+fma path: %s\n", avx2.status().message());
  }
  report->avx2_beside = avx2.status().ok();
  return report->avx2_beside &&
         run_inference_and_epoch(options, pool, "inference on avx2+fma", "epochs on avx2+fma",
                                 &report->inference_avx2, &report->epoch_avx2);
}

int run(int argc, char** argv) {
  Options options;
  const int parsed = parse(argc, argv, &options);
  if (parsed == 3) return 0;
  if (parsed != 0) return 2;
  // Before anything is planned: kernel scratch sizes depend on the path.
  if (!tools::apply_kernel_choice("rlshape-bench",
                                  options.has_kernels ? options.kernels.c_str() : nullptr)) {
    return 2;
  }
  BenchReport report;
  describe_run(argc, argv, options, &report);

  ThreadPool pool;
  const Status started = pool.start(2);
  if (!started.ok()) {
    std::fprintf(stderr, "rlshape-bench: thread pool: %s\n", started.message());
    return 1;
  }
  if (openblas_available()) openblas_set_threads(1);

  bool ok = run_cases(options, pool, &report);
  if (ok) ok = run_avx2_beside(options, pool, &report);
  if (ok && has_case(options.cases, "serve")) {
    std::fprintf(stderr, "rlshape-bench: the grid through rlshape-sim serve\n");
    ok = run_serve_case(options.serve, &report.serve);
  } else if (!has_case(options.cases, "serve")) {
    report.serve.skipped = "case not selected";
  }
  if (ok && has_case(options.cases, "torch")) {
    std::fprintf(stderr, "rlshape-bench: PyTorch peer\n");
    run_torch_peer(options.torch, &report.torch);
  } else if (!has_case(options.cases, "torch")) {
    report.torch.skipped = "case not selected";
  }
  report.load_end = load_average_1m();
  if (!ok) return 1;

  print_report(report);
  if (!options.json.empty() && !write_json(report, options.json)) return 1;
  const bool deterministic = (!report.step.checked || report.step.deterministic) &&
                             (!report.epoch.checked || report.epoch.threads_identical) &&
                             (!report.epoch_avx2.checked || report.epoch_avx2.threads_identical) &&
                             (!report.serve.ran || report.serve.identical);
  return deterministic ? 0 : 1;
}

}  // namespace
}  // namespace rls::tools::bench

int main(int argc, char** argv) {
  rls::tools::bench::reexec_without_openblas_env(argv);
  return rls::tools::bench::run(argc, argv);
}
