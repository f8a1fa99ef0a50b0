// The steps of `rlshape-sim train` and what they share. train_main (train_command.cc) runs them
// in turn: parse the command line, prepare the run folder, build the agent and the task; then
// (train_loop.cc) restore a resumed run, open scores.csv, train P, the epochs, the report. Each
// step returns kGoOn or the process's exit code, after its one line on stderr; what a step
// acquires lives in an object train_main owns, so every return releases it.
#pragma once

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "kernels/kernel_path.h"
#include "models/agent.h"
#include "models/checkpoint.h"
#include "runtime/arena.h"
#include "runtime/host/demo_folder.h"
#include "runtime/host/posix_file.h"
#include "runtime/host/thread_pool.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/run_options.h"
#include "tools/common/task.h"
#include "tools/sim/run_summary.h"

namespace rls::tools::sim::train {

constexpr const char* kCommand = "rlshape-sim train";

// A step's answer when the run goes on; any other is the exit code train_main returns.
constexpr int kGoOn = -1;

// "rlshape-sim train: <message>" on stderr, in one write when it fits the stack buffer (after
// startup an error must not allocate either); returns `code` so a step ends with `return fail()`.
[[gnu::format(printf, 2, 3)]] int fail(int code, const char* format, ...);

// The command line as the run uses it, and the run folder's file names.
struct CommandLine {
  Flags flags{kCommand, run_flag_specs(true)};
  // A resumed run's argv: its saved flags, then those given now; `flags` was parsed from it.
  std::vector<std::string> merged;
  std::vector<char*> merged_argv;
  RunOptions options;
  std::string out_dir;
  std::string args_path;
  std::string checkpoint_path;
  std::string scores_path;
  std::string summary_path;
};

// Points the kernels at the run's pool while it lives: no return leaves them a dead pool.
struct RunnerRegistration {
  RunnerRegistration() = default;
  RunnerRegistration(const RunnerRegistration&) = delete;
  RunnerRegistration& operator=(const RunnerRegistration&) = delete;
  ~RunnerRegistration() {
    if (registered) kernels::set_parallel_runner(nullptr);
  }
  bool registered = false;
};

// The run's task, workers, the one region of the plan's size and the agent bound into it, in the
// order they are made (and, backwards, released).
struct Machine {
  std::unique_ptr<Task> task;
  ThreadPool pool;
  RunnerRegistration runner;
  Plan plan;
  std::unique_ptr<void, decltype(&std::free)> region{nullptr, &std::free};
  Arena arena;
  std::unique_ptr<models::Agent> agent;
  std::vector<models::CheckpointField> task_fields;  // the task's part of each checkpoint
};

// The start every algorithm's build step shares (train_start.cc), in the order it calls them:
// the task of the run's options; the run's worker pool, given to the kernels before the plan (the
// kernels' scratch, a planned block, counts its workers); after the plan, the one region of the
// run, exactly the plan's size, with `arena` over it (the plan's failure reported first).
int create_task(const RunOptions& options, std::unique_ptr<Task>* task);
int start_workers(const RunOptions& options, ThreadPool* pool, RunnerRegistration* runner);
int take_region(const Plan& plan, std::unique_ptr<void, decltype(&std::free)>* region,
                Arena* arena);

// Steps after the agent is bound (train_loop.cc), in the order train_main runs them.
int restore_checkpoint(const CommandLine& line, Machine& m, RunRecord* run);
int open_scores(const CommandLine& line, AppendFileWriter* scores);
void print_run_header(const RunOptions& options, const Plan& plan);
// SIGINT and SIGTERM end the epoch under way early; the run then checkpoints and reports.
void stop_on_signals();
// After heap_guard::mark_startup_done() (as is all that follows): allocates nothing.
int train_potential(const CommandLine& line, const DemoFolder& demos, Machine& m, RunRecord* run);
int train_epochs(CommandLine& line, Machine& m, AppendFileWriter& scores, RunRecord* run);
int write_report(const CommandLine& line, Machine& m, AppendFileWriter& scores, RunRecord& run,
                 std::chrono::steady_clock::time_point started);

// The whole run of --algo a2c once the folder is prepared (train_a2c.cc).
int train_a2c(CommandLine& line, const DemoFolder& demos,
              std::chrono::steady_clock::time_point started);
// The whole run of --algo a3c (train_a3c.cc).
int train_a3c(CommandLine& line, const DemoFolder& demos,
              std::chrono::steady_clock::time_point started);

}  // namespace rls::tools::sim::train
