// rlshape-sim experiment: every curve of one of the paper's figures for K seeds, each run a
// separate `rlshape-sim train` process, J at a time; then a per-epoch CSV (mean, min, max of the
// score over seeds) and an SVG plot. Finished runs are not run again, stopped ones resume, and a
// run identical to one of another experiment in the same work folder is reused, not retrained.
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "runtime/demo_folder.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_options.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"
#include "tools/sim/experiment.h"
#include "tools/sim/experiment_runs.h"
#include "tools/sim/run_identity.h"

extern char** environ;

namespace rls::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim experiment";
constexpr const char* kUsage =
    "rlshape-sim experiment fig3|fig4|fig5|fig6 [--grid N | --task maze|first-person --map "
    "FILE|NAME] [--seeds K] [--epochs E] "
    "[--steps-per-epoch S] [--jobs J] [--no-reuse] [--emit-commands | --emit-slurm FILE] "
    "[train flags...] --out DIR\n"
    "       rlshape-sim experiment collect DIR\n"
    "       rlshape-sim experiment overview DIR... --out FILE.svg";

// Flags every curve sets itself, so they may not be passed through.
const char* const kCurveFlags[] = {"shaping", "target-update",   "eps-start", "grid",
                                   "epochs",  "steps-per-epoch", "seed"};
// The experiment's own flags, not passed to train.
const char* const kOwnFlags[] = {"grid",        "task",  "map",           "map-crc32",
                                 "views-crc32", "seeds", "epochs",        "steps-per-epoch",
                                 "jobs",        "out",   "emit-commands", "emit-slurm",
                                 "no-reuse"};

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

pid_t spawn(const ExperimentRun& run, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& arg : run.argv)
    argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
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

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_experiment_stop_signal(int) {
  g_stop = 1;
}

bool finished(const ExperimentRun& run, int64_t epochs) {
  return summarised_epochs(run.dir) >= epochs;
}

// Runs the pending runs J at a time. A run that another process is training (another
// experiment's, through a reused link) waits until that process ends, then is resumed here if it
// still lacks epochs. Returns the number of failed runs.
int run_pending(std::vector<ExperimentRun*> pending, int64_t epochs, int64_t jobs) {
  std::map<pid_t, ExperimentRun*> running;
  std::set<std::string> waiting_reported;
  const size_t total = pending.size();
  int done = 0, failed = 0;
  // Ctrl-C or SIGTERM: every running train gets SIGTERM (it finishes its step, writes its
  // checkpoint and exits), nothing new starts, and the experiment ends when they have.
  // No SA_RESTART: the signal must wake the blocking waitpid below.
  struct sigaction action = {};
  action.sa_handler = on_experiment_stop_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  bool stopping = false;
  while (!pending.empty() || !running.empty()) {
    if (g_stop && !stopping) {
      stopping = true;
      std::printf("stopping: %zu running train(s) write their checkpoints\n", running.size());
      std::fflush(stdout);
      for (const auto& [pid, run] : running)
        ::kill(pid, SIGTERM);
      pending.clear();
      if (running.empty()) break;
    }
    bool waiting = false;
    for (auto it = pending.begin();
         it != pending.end() && static_cast<int64_t>(running.size()) < jobs;) {
      ExperimentRun* run = *it;
      if (finished(*run, epochs)) {  // finished meanwhile by the process it waited for
        std::printf("[%d/%zu] %s seed %d finished by another process\n", ++done, total,
                    run->curve.c_str(), run->seed);
        it = pending.erase(it);
        continue;
      }
      bool busy = run_is_locked(run->dir);
      for (const auto& [pid, other] : running)
        busy |= absolute_path(other->dir) == absolute_path(run->dir);
      if (busy) {
        if (waiting_reported.insert(run->dir).second) {
          std::printf("waiting for %s seed %d: %s is being trained by another process\n",
                      run->curve.c_str(), run->seed,
                      run->reused_from.empty() ? run->dir.c_str() : run->reused_from.c_str());
        }
        waiting = true;
        ++it;
        continue;
      }
      const pid_t pid = spawn(*run, run->dir + ".log");
      if (pid < 0) {
        std::fprintf(stderr, "%s: cannot start %s\n", kCommand, run->argv[0].c_str());
        ++failed;
      } else {
        running[pid] = run;
      }
      it = pending.erase(it);
    }
    std::fflush(stdout);
    if (running.empty()) {
      if (pending.empty()) break;
      ::sleep(2);  // every remaining run waits for another process
      continue;
    }
    int wait_status = 0;
    const pid_t pid = ::waitpid(-1, &wait_status, waiting ? WNOHANG : 0);
    if (pid == 0) {
      ::sleep(1);
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;  // a stop signal: handled at the top
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    ExperimentRun* run = it->second;
    running.erase(it);
    const bool ok = WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
    failed += ok ? 0 : 1;
    const bool stopped = WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 130;
    if (stopped && stopping) failed -= 1;  // asked to stop: it checkpointed, not a failure
    std::printf("[%d/%zu] %s seed %d %s (log %s.log)\n", ++done, total, run->curve.c_str(),
                run->seed,
                ok                    ? "done"
                : stopped && stopping ? "stopped"
                                      : "FAILED",
                run->dir.c_str());
    std::fflush(stdout);
  }
  return failed;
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
  if (argc < 2 || argv[1][0] == '-') {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
      Flags(kCommand, specs)
          .print_help(stdout, kUsage, "Runs every curve of one of the paper's figures.");
      return 0;
    }
    std::fprintf(stderr,
                 "%s: name a figure (fig3, fig4, fig5, fig6), collect or overview\nusage: %s\n",
                 kCommand, kUsage);
    return 2;
  }
  const std::string figure = argv[1];
  const std::vector<CurveSpec> curves = figure_curves(figure);
  if (curves.empty()) {
    std::fprintf(stderr, "%s: unknown figure '%s' (fig3, fig4, fig5, fig6, collect or overview)\n",
                 kCommand, figure.c_str());
    return 2;
  }
  Flags flags(kCommand, specs);
  if (!flags.parse(argc - 1, argv + 1)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage, "Runs every curve of one of the paper's figures.");
    return 0;
  }
  int64_t seeds = 0, epochs = 0, steps = 0, jobs = 0, threads = 0;
  const int64_t cores = std::max(1u, std::thread::hardware_concurrency());
  TaskChoice task;
  if (!read_task_choice(flags, &task)) return 2;
  const int64_t grid = task.grid.size;
  // Each run is told its task as train records it: the map by its absolute path (or built-in name)
  // and CRC, so every seed trains on the same map from any directory.
  std::vector<std::string> task_flags = {"--grid", std::to_string(grid)};
  if (task.kind != TaskKind::kGrid) {
    task_flags = {"--task", task_name(task.kind), "--map", task.map_source};
    task_flags.insert(task_flags.end(), {"--map-crc32", crc32_text(task.map_crc32).text,
                                         "--views-crc32", crc32_text(task.views_crc32).text});
  }
  if (!flags.integer("seeds", 1, 1000, 3, &seeds) ||
      !flags.integer("epochs", 1, 10000000, 1000, &epochs) ||
      !flags.integer("steps-per-epoch", 1, 100000000, 2500, &steps) ||
      !flags.integer("jobs", 1, 256, cores, &jobs) ||
      !flags.integer("threads", 1, 64, 1, &threads)) {
    return 2;
  }
  if (!flags.has("out")) {
    std::fprintf(stderr, "%s: --out DIR is required\n", kCommand);
    return 2;
  }
  const bool emit = flags.has("emit-commands") || flags.has("emit-slurm");
  if (flags.has("emit-commands") && flags.has("emit-slurm")) {
    flags.error("emit-slurm", "and --emit-commands: choose one");
    return 2;
  }
  if (flags.has("emit-slurm") && flags.text("emit-slurm", "").empty()) {
    flags.error("emit-slurm", "needs a file name");
    return 2;
  }
  // Absolute, so the emitted lines run from any directory and on hosts sharing the filesystem.
  const std::string dir = absolute_path(flags.text("out", ""));
  // Pass-through flags, checked now by the same parser train uses, so a typo fails here once
  // instead of in every run.
  std::vector<std::string> pass_through;
  for (const auto& [name, value] : flags.given()) {
    if (listed(kOwnFlags, std::size(kOwnFlags), name)) continue;
    pass_through.push_back("--" + name);
    pass_through.push_back(value);
  }
  const std::string exe = self_path();
  std::vector<ExperimentRun> runs;
  for (const CurveSpec& curve : curves) {
    for (int seed = 1; seed <= seeds; ++seed) {
      ExperimentRun run;
      run.curve = curve.name;
      run.seed = seed;
      run.dir = curve_run_dir(dir, curve.name, seed);
      run.argv = {exe, "train"};
      run.argv.insert(run.argv.end(), task_flags.begin(), task_flags.end());
      run.argv.insert(run.argv.end(), {"--epochs", std::to_string(epochs), "--steps-per-epoch",
                                       std::to_string(steps), "--seed", std::to_string(seed)});
      run.argv.insert(run.argv.end(), curve.flags.begin(), curve.flags.end());
      run.argv.insert(run.argv.end(), pass_through.begin(), pass_through.end());
      run.argv.insert(run.argv.end(), {"--resume-or-start", "--quiet", "--out", run.dir});
      if (!identity_of(run.argv, &run.identity)) return 2;
      runs.push_back(std::move(run));
    }
  }

  // The experiment's identity; a directory made for another figure or grid is refused.
  ExperimentManifest manifest;
  manifest.figure = figure;
  manifest.grid = grid;
  manifest.seeds = seeds;
  manifest.epochs = epochs;
  manifest.steps_per_epoch = steps;
  if (task.kind != TaskKind::kGrid) {
    manifest.grid = 0;
    manifest.task = task_name(task.kind);
    manifest.map = task.map_source;
    manifest.map_crc32 = crc32_text(task.map_crc32).text;
  }
  ExperimentManifest old;
  std::string error;
  if (path_exists(manifest_file(dir)) && read_manifest(dir, &old, &error) &&
      (old.figure != figure || old.grid != manifest.grid || old.task != manifest.task ||
       old.map_crc32 != manifest.map_crc32 || old.steps_per_epoch != steps)) {
    std::fprintf(stderr,
                 "%s: --out %s holds %s on %s with %lld steps per epoch; use another "
                 "directory\n",
                 kCommand, dir.c_str(), old.figure.c_str(), manifest_task_text(old).c_str(),
                 static_cast<long long>(old.steps_per_epoch));
    return 2;
  }
  for (const CurveSpec& curve : curves) {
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
  for (ExperimentRun& run : runs)
    resolve_reuse(dir, !flags.has("no-reuse"), emit ? stderr : stdout, &run);
  if (!write_reuse_list(dir, runs)) {
    std::fprintf(stderr, "%s: cannot write %s/reused.txt\n", kCommand, dir.c_str());
    return 1;
  }
  if (emit) {
    const std::string job = task.kind == TaskKind::kGrid ? std::to_string(grid)
                                                         : std::string(task_name(task.kind)) + "-" +
                                                               crc32_text(task.map_crc32).text;
    return emit_commands(dir, "rlshape-" + figure + "-" + job, runs, epochs,
                         static_cast<int>(threads), flags.text("emit-slurm", ""));
  }

  std::vector<ExperimentRun*> pending;
  std::set<std::string> planned;  // two runs of this experiment linked to one directory run once
  int skipped = 0, reused = 0;
  for (ExperimentRun& run : runs) {
    reused += run.reused_from.empty() ? 0 : 1;
    if (finished(run, epochs)) {
      ++skipped;
    } else if (planned.insert(absolute_path(run.reused_from.empty() ? run.dir : run.reused_from))
                   .second) {
      pending.push_back(&run);
    }
  }
  std::printf(
      "%s on %s: %zu runs (%d already finished, %d reused from other experiments), "
      "%lld at a time, in %s\n",
      figure.c_str(), manifest_task_text(manifest).c_str(), runs.size(), skipped, reused,
      static_cast<long long>(jobs), dir.c_str());
  std::fflush(stdout);
  const int failed = run_pending(pending, epochs, jobs);
  const int collected = collect_experiment(dir);
  if (g_stop) return 130;
  if (failed > 0) {
    std::fprintf(stderr, "%s: %d run(s) failed; see their logs\n", kCommand, failed);
    return 1;
  }
  return collected;
}

}  // namespace rls::sim
