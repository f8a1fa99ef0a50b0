// rlshape-sim train: one training run of the paper's protocol on a task, in one arena sized by
// the plan, writing scores.csv as it goes, a checkpoint after every epoch, and summary.json at the
// end. Everything that allocates (flag parsing, the region, file names) happens before
// heap_guard::mark_startup_done(); the count after it is reported, not assumed.
//
// This file: the steps up to the bound agent, and train_main, which runs all the steps
// (train_steps.h) in turn.
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kernels/kernel_path.h"
#include "models/agent.h"
#include "models/checkpoint.h"
#include "runtime/arena.h"
#include "runtime/host/heap_guard.h"
#include "runtime/host/posix_file.h"
#include "runtime/host/thread_pool.h"
#include "runtime/plan.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/kernel_choice.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_options.h"
#include "tools/common/task.h"
#include "tools/common/task_registry.h"
#include "tools/sim/commands.h"
#include "tools/sim/demo_run.h"
#include "tools/sim/run_summary.h"
#include "tools/sim/train_run_folder.h"
#include "tools/sim/train_steps.h"

namespace rls::tools::sim {
namespace train {

[[gnu::format(printf, 2, 3)]] int fail(int code, const char* format, ...) {
  char message[8192];
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int length = std::vsnprintf(message, sizeof message, format, args);
  if (length >= 0 && static_cast<size_t>(length) < sizeof message) {
    std::fprintf(stderr, "%s: %s\n", kCommand, message);
  } else {
    std::fprintf(stderr, "%s: ", kCommand);
    std::vfprintf(stderr, format, again);
    std::fputc('\n', stderr);
  }
  va_end(again);
  va_end(args);
  return code;
}

namespace {

// The task list is the registry's (task_choices()).
std::string usage() {
  return "rlshape-sim train [--algo dqn|a2c|a3c] [--task " + task_choices() +
         "] [--grid N | --map FILE|NAME | --env-cmd \"PROGRAM ARGS\"] [--shaping on|off] "
         "[--target-update adaptive|K] [--adaptive-rule sum|code|mean] [--eps-start E] "
         "[--epochs N] [--steps-per-epoch S] [--seed S] [--threads T] "
         "[--kernels avx512|avx2|scalar|neon] [--demos DIR] --out DIR "
         "[--resume|--resume-or-start]";
}

// The flags (a resumed run's saved ones under those given now), the run's options and the kernel
// path; 0 after --help.
int parse_command_line(int argc, char** argv, CommandLine* line) {
  Flags& flags = line->flags;
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, usage().c_str(),
                     "Trains a DQN agent (or, with --algo a2c or a3c, an advantage actor-critic: "
                     "a3c's learner threads are not bit-reproducible) on a task from pixels (the "
                     "paper's N x N grid, a maze seen from above, or a maze "
                     "seen first-person), with the paper's protocol (epochs of training steps, "
                     "each followed by a greedy test session).");
    std::printf("\n%s", builtin_map_help().c_str());
    return 0;
  }
  if (!flags.has("out")) return fail(2, "--out DIR is required");
  line->out_dir = flags.text("out", "");
  const RunDir run_dir(line->out_dir);
  line->args_path = run_dir.args_file();
  line->checkpoint_path = run_dir.checkpoint_file();
  line->scores_path = run_dir.scores_file();
  line->summary_path = run_dir.summary_file();

  // A resumed run takes its saved flags back; flags given now override them. --resume-or-start
  // resumes when there is a checkpoint and starts the run otherwise (a requeued cluster task).
  const bool resuming =
      flags.has("resume") || (flags.has("resume-or-start") && file_exists(line->checkpoint_path));
  if (resuming) {
    if (!file_exists(line->checkpoint_path)) {
      return fail(2, "--resume: no checkpoint in %s", line->out_dir.c_str());
    }
    line->merged = merged_arguments(line->args_path, argc, argv);
    for (std::string& arg : line->merged)
      line->merged_argv.push_back(arg.data());
    flags = Flags(kCommand, run_flag_specs(true));
    if (!flags.parse(static_cast<int>(line->merged_argv.size()), line->merged_argv.data())) {
      return 2;
    }
  }
  if (!read_run_options(flags, &line->options)) return 2;
  line->options.resume = resuming;
  // Before the plan (kernel scratch sizes depend on the path); a resumed run's saved --kernels
  // came back with its arguments.
  const std::string& kernels = line->options.kernels;
  if (!apply_kernel_choice(kCommand, kernels.empty() ? nullptr : kernels.c_str())) return 2;
  return kGoOn;
}

// What preparing the run folder holds and settled.
struct RunFolder {
  DemoFolder demos;
  // The args lines of what the run settled: the demonstrations' set and the map as found now.
  std::vector<std::pair<std::string, std::string>> recorded;
  // Held until the process ends: a second train of the same run (another experiment, a requeued
  // task whose first copy still runs) stops at it instead of writing over this one's files.
  RunLock lock;
};

// The folder made (or found free, or found to resume), locked, and a new run's args saved; 0 when
// a resumed run has nothing left to train.
int prepare_run_folder(CommandLine& line, RunFolder* folder) {
  RunOptions& options = line.options;
  const std::string& out_dir = line.out_dir;
  // Recorded demonstrations are read whole before the run folder is touched: a bad file, or a set
  // that differs from the one a resumed run was started with, stops here with exit 2. A resumed
  // run that has already trained every epoch asked for needs none (it only reports itself), so
  // its set is checked only if it still has epochs to train (checked again under the lock).
  bool demos_checked = false;
  const bool completed = options.resume && summarised_epochs(out_dir) >= options.epochs;
  if (!options.demos.empty() && !completed) {
    if (!check_run_demos(kCommand, line.flags, options, &folder->demos)) return 2;
    folder->recorded = demo_arguments(folder->demos);
    demos_checked = true;
  }
  // The map as found now: a resumed run was checked against its recorded CRC by read_run_options.
  for (const auto& entry : task_arguments(options.task))
    folder->recorded.push_back(entry);

  bool exists = false;
  const bool free = directory_is_free(out_dir, line.flags.has("resume-or-start"), &exists);
  if (!options.resume && !free) {
    return fail(2, "--out %s exists and is not empty (use --resume to continue it)",
                out_dir.c_str());
  }
  if (!exists && ::mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return fail(1, "--out %s: cannot create the directory: %s", out_dir.c_str(),
                std::strerror(errno));
  }
  std::string lock_error;
  if (!folder->lock.acquire(out_dir, &lock_error)) return fail(1, "--out %s", lock_error.c_str());
  if (options.resume && summarised_epochs(out_dir) >= options.epochs) {
    // Nothing to train: leave the run's files as they are (its summary keeps P's report).
    if (!options.quiet) {
      std::printf("%s: %s has already completed %lld epochs\n", kCommand, out_dir.c_str(),
                  static_cast<long long>(summarised_epochs(out_dir)));
    }
    return 0;
  }
  if (!options.demos.empty() && !demos_checked) {
    // Complete before the lock but not now (another process rewrote its summary): it trains.
    // The set's lines go before the map's, where the first check puts them.
    if (!check_run_demos(kCommand, line.flags, options, &folder->demos)) return 2;
    const auto demo_lines = demo_arguments(folder->demos);
    folder->recorded.insert(folder->recorded.begin(), demo_lines.begin(), demo_lines.end());
  }
  if (!options.resume) {
    const Status status = save_arguments(line.flags, folder->recorded, line.args_path);
    if (!status.ok()) {
      return fail(1, "cannot write %s: %s", line.args_path.c_str(), status.message());
    }
  }
  return kGoOn;
}

int build_agent_and_task(const RunOptions& options, Machine* m) {
  int code = create_task(options, &m->task);
  if (code == kGoOn) code = start_workers(options, &m->pool, &m->runner);
  if (code != kGoOn) return code;
  models::Agent::plan(options.agent, m->plan);
  m->task->plan(m->plan);
  code = take_region(m->plan, &m->region, &m->arena);
  if (code != kGoOn) return code;
  m->agent = std::make_unique<models::Agent>();
  Status status = m->agent->bind(options.agent, m->arena);
  if (status.ok()) status = m->task->bind(m->arena);
  if (!status.ok()) return fail(1, "%s", status.message());
  m->task_fields = checkpoint_task_fields(options);
  return kGoOn;
}

}  // namespace
}  // namespace train

int train_main(int argc, char** argv) {
  const auto started = std::chrono::steady_clock::now();
  train::CommandLine line;
  int code = train::parse_command_line(argc, argv, &line);
  if (code != train::kGoOn) return code;
  train::RunFolder folder;
  code = train::prepare_run_folder(line, &folder);
  if (code != train::kGoOn) return code;
  if (line.options.algo == Algo::kA2c) return train::train_a2c(line, folder.demos, started);
  if (line.options.algo == Algo::kA3c) return train::train_a3c(line, folder.demos, started);
  train::Machine machine;
  code = train::build_agent_and_task(line.options, &machine);
  if (code != train::kGoOn) return code;

  RunRecord run;
  run.options = &line.options;
  run.planned = machine.plan.total_bytes();
  run.counters = &machine.agent->counters();
  run.resumed = line.options.resume;
  if (line.options.resume) {
    code = train::restore_checkpoint(line, machine, &run);
    if (code != train::kGoOn) return code;
  }
  AppendFileWriter scores;  // the one owner of scores.csv: every return below closes it
  code = train::open_scores(line, &scores);
  if (code != train::kGoOn) return code;
  if (!line.options.quiet) train::print_run_header(line.options, machine.plan);
  train::stop_on_signals();

  heap_guard::mark_startup_done();

  if (!line.options.resume && models::uses_potential(line.options.agent)) {
    code = train::train_potential(line, folder.demos, machine, &run);
    if (code != train::kGoOn) return code;
  }
  code = train::train_epochs(line, machine, scores, &run);
  if (code != train::kGoOn) return code;
  return train::write_report(line, machine, scores, run, started);
}

}  // namespace rls::tools::sim
