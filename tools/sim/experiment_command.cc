// rlshape-sim experiment: every curve of one of the paper's figures for K seeds, each run a
// separate `rlshape-sim train` process, J at a time; then a per-epoch CSV (mean, min, max of the
// score over seeds) and an SVG plot. Finished runs are not run again, stopped ones resume, and a
// run identical to one of another experiment in the same work folder is reused, not retrained.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "runtime/crc32.h"
#include "runtime/host/demo_folder.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_options.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"
#include "tools/sim/experiment.h"
#include "tools/sim/experiment_jobs.h"
#include "tools/sim/experiment_runs.h"
#include "tools/sim/run_identity.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim experiment";
constexpr const char* kUsage =
    "rlshape-sim experiment fig3|fig4|fig5|fig6|a2c|algorithms|a3c [--grid N | --task "
    "maze|first-person --map "
    "FILE|NAME] [--seeds K] [--epochs E] "
    "[--steps-per-epoch S] [--jobs J] [--no-reuse] [--emit-commands | --emit-slurm FILE] "
    "[train flags...] --out DIR\n"
    "       rlshape-sim experiment collect DIR\n"
    "       rlshape-sim experiment overview DIR... --out FILE.svg";

// Flags every curve sets itself, so they may not be passed through.
// Flags every curve sets itself, so they may not be passed through.
const char* const kCurveFlags[] = {"shaping", "target-update",   "eps-start", "grid",
                                   "epochs",  "steps-per-epoch", "seed"};
// The experiment's own flags, not passed to train.
const char* const kOwnFlags[] = {"grid",        "task",    "map",           "map-crc32",
                                 "views-crc32", "seeds",   "epochs",        "steps-per-epoch",
                                 "jobs",        "out",     "emit-commands", "emit-slurm",
                                 "no-reuse",    "env-cmd", "env-timeout",   "env-hello"};
constexpr const char* kSummary =
    "Runs every curve of a figure: the paper's (fig3-fig6, DQN), shaping against plain A2C (a2c), "
    "both algorithms with and without shaping (algorithms), or shaped A3C against shaped A2C "
    "(a3c).";

bool listed(const char* const* names, size_t count, const std::string& name) {
  for (size_t i = 0; i < count; ++i) {
    if (name == names[i]) return true;
  }
  return false;
}

std::string self_path() {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return "rlshape-sim";
  path[n] = '\0';
  return path;
}

// The identity of a run's options, parsed from its train arguments by train's own parser.
bool identity_of(const std::vector<std::string>& argv, std::string* identity) {
  std::vector<std::string> args(argv.begin() + 1, argv.end());
  std::vector<char*> pointers;
  for (std::string& arg : args)
    pointers.push_back(arg.data());
  Flags flags(kCommand, run_flag_specs(true));
  RunOptions options;
  if (!flags.parse(static_cast<int>(pointers.size()), pointers.data()) ||
      !read_run_options(flags, &options)) {
    return false;
  }
  *identity = run_identity(options);
  return true;
}

// What the command line asks for, checked.
struct ExperimentSetup {
  std::string figure;
  std::vector<CurveSpec> curves;
  TaskChoice task;
  int64_t grid = 0;
  int64_t seeds = 0, epochs = 0, steps = 0, jobs = 0, threads = 0;
  std::string dir;  // absolute, so the emitted lines run from any directory and host
  bool reuse = true;
  bool emit = false;
  std::string slurm_path;
  // How each run is told its task and the flags passed through to every train.
  std::vector<std::string> task_flags;
  std::vector<std::string> pass_through;
};

std::vector<FlagSpec> experiment_flag_specs() {
  std::vector<FlagSpec> specs = {
      {"grid", "N", "grid size (2..1000; default 5)"},
      {"seeds", "K", "seeds per curve (1..1000; default 3)"},
      {"epochs", "E", "epochs per run (default 1000, the paper's)"},
      {"steps-per-epoch", "S", "training steps per epoch (default 2500)"},
      {"jobs", "J", "runs at a time (default: the number of cores)"},
      {"out", "DIR", "experiment directory (required)"},
      {"no-reuse", nullptr,
       "train every run here, even one identical to a run of another experiment in DIR's parent"},
      {"emit-commands", nullptr,
       "prepare DIR, print the runs' command lines (also in DIR/commands.txt), run nothing"},
      {"emit-slurm", "FILE", "prepare DIR and write an sbatch job array running the commands"},
  };
  for (const FlagSpec& spec : run_flag_specs(false)) {
    if (!listed(kCurveFlags, std::size(kCurveFlags), spec.name)) specs.push_back(spec);
  }
  return specs;
}

// The figure named first; false with *code the exit code for help, a missing or unknown one.
bool read_figure(int argc, char** argv, const std::vector<FlagSpec>& specs, ExperimentSetup* setup,
                 int* code) {
  if (argc < 2 || argv[1][0] == '-') {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
      Flags(kCommand, specs).print_help(stdout, kUsage, kSummary);
      *code = 0;
      return false;
    }
    std::fprintf(stderr,
                 "%s: name a figure (fig3, fig4, fig5, fig6, a2c, algorithms, a3c), collect or "
                 "overview\nusage: %s\n",
                 kCommand, kUsage);
    *code = 2;
    return false;
  }
  setup->figure = argv[1];
  setup->curves = figure_curves(setup->figure);
  if (setup->curves.empty()) {
    std::fprintf(
        stderr,
        "%s: unknown figure '%s' (fig3, fig4, fig5, fig6, a2c, algorithms, a3c, collect or "
        "overview)\n",
        kCommand, setup->figure.c_str());
    *code = 2;
    return false;
  }
  return true;
}

// The flags after the figure, in the order they are checked; false after the one-line error.
bool read_setup_flags(const Flags& flags, ExperimentSetup* setup) {
  const int64_t cores = std::max(1u, std::thread::hardware_concurrency());
  if (!read_task_choice(flags, &setup->task)) return false;
  const TaskChoice& task = setup->task;
  setup->grid = task.grid.size;
  // Each run is told its task as train records it.
  setup->task_flags = task.task->experiment(task).flags;
  if (!flags.integer("seeds", 1, 1000, 3, &setup->seeds) ||
      !flags.integer("epochs", 1, 10000000, 1000, &setup->epochs) ||
      !flags.integer("steps-per-epoch", 1, 100000000, 2500, &setup->steps) ||
      !flags.integer("jobs", 1, 256, cores, &setup->jobs) ||
      !flags.integer("threads", 1, 64, 1, &setup->threads)) {
    return false;
  }
  if (!flags.has("out")) {
    std::fprintf(stderr, "%s: --out DIR is required\n", kCommand);
    return false;
  }
  // Each curve names its algorithm, as it names its shaping.
  if (flags.has("algo")) {
    flags.error("algo", "'" + flags.text("algo", "") +
                            "': the figure names each curve's algorithm (fig3-fig6 DQN, a2c A2C, "
                            "algorithms both, a3c A3C and A2C)");
    return false;
  }
  if (flags.has("emit-commands") && flags.has("emit-slurm")) {
    flags.error("emit-slurm", "and --emit-commands: choose one");
    return false;
  }
  if (flags.has("emit-slurm") && flags.text("emit-slurm", "").empty()) {
    flags.error("emit-slurm", "needs a file name");
    return false;
  }
  setup->emit = flags.has("emit-commands") || flags.has("emit-slurm");
  setup->slurm_path = flags.text("emit-slurm", "");
  setup->reuse = !flags.has("no-reuse");
  setup->dir = absolute_path(flags.text("out", ""));
  // Pass-through flags, checked in plan_runs by the same parser train uses, so a typo fails here
  // once instead of in every run.
  for (const auto& [name, value] : flags.given()) {
    if (listed(kOwnFlags, std::size(kOwnFlags), name)) continue;
    setup->pass_through.push_back("--" + name);
    setup->pass_through.push_back(value);
  }
  return true;
}

// Parse: false with *code the exit code when the command ends here (help or bad usage).
bool parse_experiment(int argc, char** argv, ExperimentSetup* setup, int* code) {
  const std::vector<FlagSpec> specs = experiment_flag_specs();
  if (!read_figure(argc, argv, specs, setup, code)) return false;
  Flags flags(kCommand, specs);
  *code = 2;
  if (!flags.parse(argc - 1, argv + 1)) return false;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage, kSummary);
    *code = 0;
    return false;
  }
  return read_setup_flags(flags, setup);
}

// Every curve's seeds as train command lines; false when train's parser refuses one.
bool plan_runs(const ExperimentSetup& setup, std::vector<ExperimentRun>* runs) {
  const std::string exe = self_path();
  for (const CurveSpec& curve : setup.curves) {
    for (int seed = 1; seed <= setup.seeds; ++seed) {
      ExperimentRun run;
      run.curve = curve.name;
      run.seed = seed;
      run.dir = curve_run_dir(setup.dir, curve.name, seed);
      run.argv = {exe, "train"};
      run.argv.insert(run.argv.end(), setup.task_flags.begin(), setup.task_flags.end());
      run.argv.insert(run.argv.end(),
                      {"--epochs", std::to_string(setup.epochs), "--steps-per-epoch",
                       std::to_string(setup.steps), "--seed", std::to_string(seed)});
      run.argv.insert(run.argv.end(), curve.flags.begin(), curve.flags.end());
      run.argv.insert(run.argv.end(), setup.pass_through.begin(), setup.pass_through.end());
      run.argv.insert(run.argv.end(), {"--resume-or-start", "--quiet", "--out", run.dir});
      if (!identity_of(run.argv, &run.identity)) return false;
      runs->push_back(std::move(run));
    }
  }
  return true;
}

ExperimentManifest manifest_of(const ExperimentSetup& setup) {
  ExperimentManifest manifest;
  manifest.figure = setup.figure;
  manifest.grid = setup.grid;
  manifest.seeds = setup.seeds;
  manifest.epochs = setup.epochs;
  manifest.steps_per_epoch = setup.steps;
  for (const std::string& word : setup.pass_through) {
    if (!word.empty()) manifest.flags += (manifest.flags.empty() ? "" : " ") + word;
  }
  const TaskRunNames names = setup.task.task->experiment(setup.task);
  if (!names.crc32.empty()) {
    manifest.grid = 0;
    manifest.task = names.task;
    manifest.map = names.map;
    manifest.map_crc32 = names.crc32;
  }
  return manifest;
}

// DIR made or checked (a directory made for another figure or task is refused), its manifest
// written and each run's reuse resolved. Returns 0, or the exit code after the error.
int prepare_directory(const ExperimentSetup& setup, std::vector<ExperimentRun>* runs) {
  const std::string& dir = setup.dir;
  const ExperimentManifest manifest = manifest_of(setup);
  ExperimentManifest old;
  std::string error;
  if (path_exists(manifest_file(dir)) && read_manifest(dir, &old, &error) &&
      (old.figure != manifest.figure || old.grid != manifest.grid || old.task != manifest.task ||
       old.map_crc32 != manifest.map_crc32 || old.steps_per_epoch != manifest.steps_per_epoch)) {
    std::fprintf(stderr,
                 "%s: --out %s holds %s on %s with %lld steps per epoch; use another "
                 "directory\n",
                 kCommand, dir.c_str(), old.figure.c_str(), manifest_task_text(old).c_str(),
                 static_cast<long long>(old.steps_per_epoch));
    return 2;
  }
  for (const CurveSpec& curve : setup.curves) {
    if (!make_directories(dir + "/" + curve.name, &error)) {
      std::fprintf(stderr, "%s: --out %s: cannot create %s\n", kCommand, dir.c_str(),
                   error.c_str());
      return 1;
    }
  }
  const Status written = write_text_atomically(manifest_file(dir), manifest_text(manifest));
  if (!written.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, written.message());
    return 1;
  }
  for (ExperimentRun& run : *runs)
    resolve_reuse(dir, setup.reuse, setup.emit ? stderr : stdout, &run);
  if (!write_reuse_list(dir, *runs)) {
    std::fprintf(stderr, "%s: cannot write %s/reused.txt\n", kCommand, dir.c_str());
    return 1;
  }
  return 0;
}

int emit(const ExperimentSetup& setup, const std::vector<ExperimentRun>& runs) {
  const TaskRunNames names = setup.task.task->experiment(setup.task);
  const std::string job =
      names.crc32.empty() ? std::to_string(setup.grid) : names.task + "-" + names.crc32;
  return emit_commands(setup.dir, "rlshape-" + setup.figure + "-" + job, runs, setup.epochs,
                       static_cast<int>(setup.threads), setup.slurm_path);
}

// Trains what is not finished (two runs linked to one directory run once), then collects.
int run_and_collect(const ExperimentSetup& setup, std::vector<ExperimentRun>& runs) {
  std::vector<ExperimentRun*> pending;
  std::set<std::string> planned;
  int skipped = 0, reused = 0;
  for (ExperimentRun& run : runs) {
    reused += run.reused_from.empty() ? 0 : 1;
    if (run_finished(run, setup.epochs)) {
      ++skipped;
    } else if (planned.insert(absolute_path(run.reused_from.empty() ? run.dir : run.reused_from))
                   .second) {
      pending.push_back(&run);
    }
  }
  std::printf(
      "%s on %s: %zu runs (%d already finished, %d reused from other experiments), "
      "%lld at a time, in %s\n",
      setup.figure.c_str(), manifest_task_text(manifest_of(setup)).c_str(), runs.size(), skipped,
      reused, static_cast<long long>(setup.jobs), setup.dir.c_str());
  std::fflush(stdout);
  const int failed = run_pending(pending, setup.epochs, setup.jobs);
  const int collected = collect_experiment(setup.dir);
  if (experiment_stop_requested()) return 130;
  if (failed > 0) {
    std::fprintf(stderr, "%s: %d run(s) failed; see their logs\n", kCommand, failed);
    return 1;
  }
  return collected;
}

}  // namespace

int experiment_main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "collect") == 0) {
    if (argc != 3) {
      std::fprintf(stderr, "usage: rlshape-sim experiment collect DIR\n");
      return 2;
    }
    return collect_experiment(argv[2]);
  }
  if (argc >= 2 && std::strcmp(argv[1], "overview") == 0) return overview_main(argc - 1, argv + 1);
  ExperimentSetup setup;
  int code = 0;
  if (!parse_experiment(argc, argv, &setup, &code)) return code;
  std::vector<ExperimentRun> runs;
  if (!plan_runs(setup, &runs)) return 2;
  code = prepare_directory(setup, &runs);
  if (code != 0) return code;
  return setup.emit ? emit(setup, runs) : run_and_collect(setup, runs);
}

}  // namespace rls::tools::sim
