// rlshape-sim train: one training run of the paper's protocol on a task, in one arena sized by
// the plan, writing scores.csv as it goes, a checkpoint after every epoch, and summary.json at the
// end. Everything that allocates (flag parsing, the region, file names) happens before
// heap_guard::mark_startup_done(); the count after it is reported, not assumed.
#include <sys/stat.h>
#include <unistd.h>

#include <dirent.h>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "kernels/kernel_path.h"
#include "kernels/kernel_table.h"
#include "models/agent.h"
#include "models/checkpoint.h"
#include "models/protocol.h"
#include "runtime/arena.h"
#include "runtime/heap_guard.h"
#include "runtime/plan.h"
#include "runtime/posix_file.h"
#include "runtime/thread_pool.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/kernel_choice.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_options.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"
#include "tools/sim/demo_run.h"
#include "tools/sim/run_summary.h"

namespace rls::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim train";
constexpr const char* kUsage =
    "rlshape-sim train [--task grid|maze|first-person] [--grid N | --map FILE|NAME] "
    "[--shaping on|off] [--target-update adaptive|K] "
    "[--adaptive-rule sum|code|mean] [--eps-start E] [--epochs N] [--steps-per-epoch S] "
    "[--seed S] [--threads T] [--kernels avx512|avx2|scalar|neon] [--demos DIR] --out DIR "
    "[--resume|--resume-or-start]";

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) {
  g_stop = 1;
}

// A run file's temporary ("checkpoint.tmp", "args.tmp", ...): what a process killed while writing
// that file leaves. It is never read, and the next write of the file truncates it.
bool is_leftover_temporary(const char* name) {
  const size_t length = std::strlen(name);
  if (length <= 4 || std::strcmp(name + length - 4, ".tmp") != 0) return false;
  const std::string stem(name, length - 4);
  return RunDir::is_pre_checkpoint_file(stem) || stem == "checkpoint";
}

// Whether `path` may hold a new run: missing, empty, or (with `allow_stale`) holding only the files
// of a run that stopped before its first checkpoint, which cannot be resumed. Those include the
// temporaries of a process killed while writing its args or its first checkpoint: without them
// here, --resume-or-start refused the folder such a kill left, though it holds nothing to resume.
bool directory_is_free(const std::string& path, bool allow_stale, bool* exists) {
  struct stat info;
  *exists = ::stat(path.c_str(), &info) == 0;
  if (!*exists) return true;
  if (!S_ISDIR(info.st_mode)) return false;
  DIR* dir = ::opendir(path.c_str());
  if (dir == nullptr) return false;
  bool free = true;
  while (dirent* entry = ::readdir(dir)) {
    const char* name = entry->d_name;
    if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
    if (!allow_stale || !(RunDir::is_pre_checkpoint_file(name) || is_leftover_temporary(name))) {
      free = false;
      break;
    }
  }
  ::closedir(dir);
  return free;
}

// The run's flags, one "name=value" a line, so --resume can take them back; `recorded` replaces
// or adds flags whose values the run settled (the demonstrations' folder, pairs and CRCs).
Status save_arguments(const Flags& flags,
                      const std::vector<std::pair<std::string, std::string>>& recorded,
                      const std::string& path) {
  std::string text;
  for (const auto& [name, value] : flags.given()) {
    bool replaced = false;
    for (const auto& entry : recorded)
      replaced |= entry.first == name;
    if (replaced || name == "resume" || name == "resume-or-start" || name == "quiet" ||
        name == "out") {
      continue;
    }
    text += name + '=' + value + '\n';
  }
  for (const auto& [name, value] : recorded)
    text += name + '=' + value + '\n';
  return write_text_atomically(path, text);
}

// Rebuilds argv from the saved arguments plus those given now (which win: e.g. more --epochs).
std::vector<std::string> merged_arguments(const std::string& path, int argc, char** argv) {
  std::vector<std::string> args = {argv[0]};
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> given_names;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) == 0) given_names.push_back(arg.substr(2, arg.find('=') - 2));
  }
  while (std::getline(in, line)) {
    const size_t equals = line.find('=');
    if (equals == std::string::npos) continue;
    const std::string name = line.substr(0, equals);
    bool overridden = false;
    for (const std::string& given : given_names)
      overridden |= given == name;
    if (!overridden) args.push_back("--" + line);
  }
  for (int i = 1; i < argc; ++i)
    args.push_back(argv[i]);
  return args;
}

// The terminal's progress line, rewritten in place every few hundred steps.
struct Progress {
  const RunOptions* options;
  const models::ProtocolState* protocol;
  const models::Agent* agent;
  std::chrono::steady_clock::time_point started;
  int64_t env_steps_at_start;
};

void format_duration(double seconds, char* out, size_t size) {
  const long long total = static_cast<long long>(seconds);
  if (total >= 3600) {
    std::snprintf(out, size, "%lldh%02lldm", total / 3600, total / 60 % 60);
  } else {
    std::snprintf(out, size, "%lldm%02llds", total / 60, total % 60);
  }
}

extern "C" void print_progress(void* context, int64_t step_in_epoch) {
  const Progress& p = *static_cast<const Progress*>(context);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - p.started).count();
  const int64_t done = p.agent->counters().env_steps - p.env_steps_at_start;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const int64_t total = p.options->epochs * p.options->protocol.steps_per_epoch;
  const int64_t finished = p.protocol->epoch * p.options->protocol.steps_per_epoch + step_in_epoch;
  char eta[32];
  format_duration(rate > 0 ? static_cast<double>(total - finished) / rate : 0.0, eta, sizeof(eta));
  const models::AgentCounters& c = p.agent->counters();
  std::printf(
      "\r\033[Kepoch %lld/%lld  step %lld/%lld  score %lld  loss %.4f  eps %.3f  "
      "%.0f steps/s  %s left",
      static_cast<long long>(p.protocol->epoch + 1), static_cast<long long>(p.options->epochs),
      static_cast<long long>(step_in_epoch),
      static_cast<long long>(p.options->protocol.steps_per_epoch),
      static_cast<long long>(p.protocol->score),
      c.loss_count > 0 ? c.loss_accumulator / static_cast<double>(c.loss_count) : 0.0,
      static_cast<double>(p.agent->epsilon()), rate, eta);
  std::fflush(stdout);
}

Status write_checkpoint(const char* path, const models::Agent& agent,
                        const models::ProtocolState& protocol,
                        const models::CheckpointField* fields, int field_count) {
  AtomicFileWriter writer;
  RLS_RETURN_IF_ERROR(writer.open(path));
  RLS_RETURN_IF_ERROR(models::save_checkpoint(agent, protocol, fields, field_count, writer));
  return writer.commit();
}

// Keeps the rows of epochs 1..epochs of an existing scores.csv (a resumed run rewrites later ones).
// Each row is on the disk before the checkpoint of its epoch (train_main syncs it first), so a
// file with fewer whole rows than the checkpoint's epochs was damaged outside the run: refused,
// since resuming would leave those epochs out of the scores for good.
Status truncate_scores(const std::string& path, int64_t epochs) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!read_whole_file(path, &bytes, &error)) {
    return Status::Error(StatusCode::kIoError, "%s", error.c_str());
  }
  size_t kept = 0;
  int64_t rows = -1;  // the header is row 0
  while (rows < epochs) {
    const uint8_t* end =
        static_cast<const uint8_t*>(std::memchr(bytes.data() + kept, '\n', bytes.size() - kept));
    if (end == nullptr) break;  // only whole lines count: a torn last row is dropped
    kept = static_cast<size_t>(end - bytes.data()) + 1;
    ++rows;
  }
  if (rows < epochs) {
    return Status::Error(
        StatusCode::kDataLoss, "%s holds %lld whole rows, but the checkpoint is after epoch %lld",
        path.c_str(), static_cast<long long>(rows < 0 ? 0 : rows), static_cast<long long>(epochs));
  }
  if (kept == bytes.size()) return Status::Ok();  // nothing to drop: the file stays as it is
  return write_file_atomically(path, bytes.data(), kept);
}

}  // namespace

int train_main(int argc, char** argv) {
  const auto started = std::chrono::steady_clock::now();
  Flags flags(kCommand, run_flag_specs(true));
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage,
                     "Trains a DQN agent on a task from pixels (the paper's N x N grid, a maze "
                     "seen from above, or a maze seen first-person), with the paper's protocol "
                     "(epochs of training steps, each followed by a greedy test session).");
    std::printf("\n%s", builtin_map_help().c_str());
    return 0;
  }
  if (!flags.has("out")) {
    std::fprintf(stderr, "%s: --out DIR is required\n", kCommand);
    return 2;
  }
  const std::string out_dir = flags.text("out", "");
  const RunDir run_dir(out_dir);
  const std::string args_path = run_dir.args_file();
  const std::string checkpoint_path = run_dir.checkpoint_file();
  const std::string scores_path = run_dir.scores_file();
  const std::string summary_path = run_dir.summary_file();

  // A resumed run takes its saved flags back; flags given now override them. --resume-or-start
  // resumes when there is a checkpoint and starts the run otherwise (a requeued cluster task).
  const bool resuming =
      flags.has("resume") || (flags.has("resume-or-start") && file_exists(checkpoint_path));
  std::vector<std::string> merged;
  std::vector<char*> merged_argv;
  if (resuming) {
    if (!file_exists(checkpoint_path)) {
      std::fprintf(stderr, "%s: --resume: no checkpoint in %s\n", kCommand, out_dir.c_str());
      return 2;
    }
    merged = merged_arguments(args_path, argc, argv);
    for (std::string& arg : merged)
      merged_argv.push_back(arg.data());
    flags = Flags(kCommand, run_flag_specs(true));
    if (!flags.parse(static_cast<int>(merged_argv.size()), merged_argv.data())) return 2;
  }
  RunOptions options;
  if (!read_run_options(flags, &options)) return 2;
  options.resume = resuming;
  // Before the plan (kernel scratch sizes depend on the path); a resumed run's saved --kernels
  // came back with its arguments.
  if (!apply_kernel_choice(kCommand, options.kernels.empty() ? nullptr : options.kernels.c_str())) {
    return 2;
  }

  // Recorded demonstrations are read whole before the run folder is touched: a bad file, or a set
  // that differs from the one a resumed run was started with, stops here with exit 2. A resumed
  // run that has already trained every epoch asked for needs none (it only reports itself), so
  // its set is checked only if it still has epochs to train (checked again under the lock).
  DemoFolder demos;
  std::vector<std::pair<std::string, std::string>> recorded;
  bool demos_checked = false;
  const bool completed = options.resume && summarised_epochs(out_dir) >= options.epochs;
  if (!options.demos.empty() && !completed) {
    if (!check_run_demos(kCommand, flags, options, &demos)) return 2;
    recorded = demo_arguments(demos);
    demos_checked = true;
  }
  // The map as found now: a resumed run was checked against its recorded CRC by read_run_options.
  for (const auto& entry : task_arguments(options.task))
    recorded.push_back(entry);

  bool exists = false;
  const bool free = directory_is_free(out_dir, flags.has("resume-or-start"), &exists);
  if (!options.resume && !free) {
    std::fprintf(stderr, "%s: --out %s exists and is not empty (use --resume to continue it)\n",
                 kCommand, out_dir.c_str());
    return 2;
  }
  if (!exists && ::mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "%s: --out %s: cannot create the directory: %s\n", kCommand,
                 out_dir.c_str(), std::strerror(errno));
    return 1;
  }
  // Held until the process ends: a second train of the same run (another experiment, a requeued
  // task whose first copy still runs) stops here instead of writing over this one's files.
  Status status;
  RunLock lock;
  std::string lock_error;
  if (!lock.acquire(out_dir, &lock_error)) {
    std::fprintf(stderr, "%s: --out %s\n", kCommand, lock_error.c_str());
    return 1;
  }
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
    if (!check_run_demos(kCommand, flags, options, &demos)) return 2;
    recorded = demo_arguments(demos);
  }
  if (!options.resume) {
    status = save_arguments(flags, recorded, args_path);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: cannot write %s: %s\n", kCommand, args_path.c_str(),
                   status.message());
      return 1;
    }
  }

  auto task = std::make_unique<Task>();
  status = task->create(options.task);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }

  // The pool comes before the plan: the kernels' scratch (a planned block) counts its workers.
  ThreadPool pool;
  status = pool.start(options.threads);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }
  kernels::set_parallel_runner(&pool);

  Plan plan;
  models::Agent::plan(options.agent, plan);
  task->plan(plan);
  if (!plan.status().ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, plan.status().message());
    return 1;
  }
  // The one region of the run, exactly the planned size.
  const size_t region_bytes = (plan.total_bytes() + 63) / 64 * 64;
  std::unique_ptr<void, decltype(&std::free)> region(std::aligned_alloc(64, region_bytes),
                                                     &std::free);
  if (!region) {
    std::fprintf(stderr, "%s: cannot allocate the %s B arena\n", kCommand,
                 grouped(region_bytes).text);
    return 1;
  }
  Arena arena(region.get(), plan.total_bytes());
  auto agent = std::make_unique<models::Agent>();
  status = agent->bind(options.agent, arena);
  if (status.ok()) status = task->bind(arena);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }

  const std::vector<models::CheckpointField> task_list = checkpoint_task_fields(options);
  const models::CheckpointField* task_fields = task_list.data();
  const int task_field_count = static_cast<int>(task_list.size());

  RunRecord run;
  run.options = &options;
  run.planned = plan.total_bytes();
  run.counters = &agent->counters();
  run.resumed = options.resume;
  if (options.resume) {
    FileReader reader;
    status = reader.open(checkpoint_path.c_str());
    if (status.ok()) {
      status =
          models::load_checkpoint(*agent, &run.protocol, task_fields, task_field_count, reader);
    }
    if (!status.ok()) {
      std::fprintf(stderr, "%s: --resume: %s\n", kCommand, status.message());
      return 1;
    }
    status = truncate_scores(scores_path, run.protocol.epoch);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: --resume: cannot rewrite %s: %s\n", kCommand, scores_path.c_str(),
                   status.message());
      return 1;
    }
    // P was trained by the run's first process, not this one: its report comes back from the
    // summary that process (or the last resumed one) wrote, before this run rewrites it.
    if (models::uses_potential(options.agent)) {
      run.potential_reported = read_summary_potential(summary_path, &run.potential);
    }
  }

  // The one owner of scores.csv: every return below closes it. Through the runtime's file layer
  // (not stdio, whose write errors it ignored: a row lost to a full disk went unnoticed, and the
  // checkpoint after it made the loss permanent), one write call per row, with no buffer to
  // allocate after startup.
  AppendFileWriter scores;
  status = scores.open(scores_path.c_str(), options.resume ? AppendFileWriter::Mode::kAppend
                                                           : AppendFileWriter::Mode::kTruncate);
  if (status.ok() && !options.resume) {
    static constexpr char kHeader[] =
        "epoch,test_success,score,env_steps,grad_steps,target_updates,mean_loss,epsilon,"
        "seconds\n";
    status = scores.write(kHeader, sizeof(kHeader) - 1);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s: cannot write %s: %s\n", kCommand, scores_path.c_str(),
                 status.message());
    return 1;
  }
  if (!options.quiet) {
    std::printf(
        "rlshape-sim train: %s, shaping %s, target update %s, %lld epochs of "
        "%lld steps, seed %llu\n",
        task_description(options.task).c_str(), options.agent.shaping ? "on" : "off",
        target_update_text(options.agent).c_str(), static_cast<long long>(options.epochs),
        static_cast<long long>(options.protocol.steps_per_epoch),
        static_cast<unsigned long long>(options.agent.seed));
    std::printf("arena %s B planned in %d blocks; kernels %s, %d thread%s\n",
                grouped(plan.total_bytes()).text, plan.block_count(),
                kernels::kernel_path_name(kernels::active_kernel_path()), options.threads,
                options.threads == 1 ? "" : "s");
    char table_line[1024];
    kernels::kernel_table_describe(kernels::kernel_table(), table_line, sizeof table_line);
    std::printf("kernel table %s\n", table_line);
    std::fflush(stdout);
  }
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);

  heap_guard::mark_startup_done();

  if (!options.resume && models::uses_potential(options.agent)) {
    int32_t count = 0;
    if (options.demos.empty()) {
      status = task->collect_demonstrations(options.demo_episodes, agent->demonstration_frames(),
                                            agent->demonstration_actions(),
                                            options.agent.max_demonstrations, &count);
    } else {
      status = load_demo_folder(demos, options.agent.actions, agent->demonstration_frames(),
                                agent->demonstration_actions(), options.agent.max_demonstrations);
      count = static_cast<int32_t>(demos.pairs);
      if (!status.ok()) {
        std::fprintf(stderr, "%s: --demos %s: %s\n", kCommand, demos.dir, status.message());
        return 1;
      }
    }
    if (status.ok()) status = agent->train_potential(count, &run.potential);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
      return 1;
    }
    run.potential_reported = true;
    if (!options.quiet) {
      std::printf("P trained on %d %s pairs: loss %.6f, %s agreement %.1f%%\n",
                  run.potential.samples, options.demos.empty() ? "demonstration" : "recorded",
                  static_cast<double>(run.potential.final_loss),
                  options.demos.empty() ? "teacher" : "recorded-action",
                  100.0 * static_cast<double>(run.potential.teacher_agreement));
      std::fflush(stdout);
    }
  }

  const char* checkpoint_file = checkpoint_path.c_str();
  auto epoch_started = std::chrono::steady_clock::now();
  // The progress line is for people at a terminal; logs and pipes get only the summary lines.
  const bool interactive = !options.quiet && ::isatty(STDOUT_FILENO) == 1;
  Progress progress{&options, &run.protocol, agent.get(), epoch_started,
                    agent->counters().env_steps};
  if (interactive) {
    options.protocol.on_progress = print_progress;
    options.protocol.progress_context = &progress;
    options.protocol.progress_every = 100;
  }
  while (run.protocol.epoch < options.epochs) {
    models::EpochResult result;
    status = models::run_epoch(*agent, task->environment(), options.protocol, run.protocol, &g_stop,
                               &result);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: epoch %lld: %s\n", kCommand,
                   static_cast<long long>(run.protocol.epoch + 1), status.message());
      return 1;
    }
    if (result.interrupted) {
      run.interrupted = true;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - epoch_started).count();
    epoch_started = now;
    char row[512];
    const int length = std::snprintf(
        row, sizeof(row), "%lld,%d,%lld,%lld,%lld,%lld,%.6g,%.4f,%.3f\n",
        static_cast<long long>(result.epoch), result.test_success ? 1 : 0,
        static_cast<long long>(result.score), static_cast<long long>(result.env_steps),
        static_cast<long long>(result.grad_steps), static_cast<long long>(result.target_updates),
        static_cast<double>(result.mean_loss), static_cast<double>(result.epsilon), seconds);
    // The row is synced before the checkpoint of its epoch is written: after a crash (or a lost
    // write-back) the checkpoint is never ahead of the scores, which --resume relies on.
    status = scores.write(row, static_cast<size_t>(length));
    if (status.ok()) status = scores.sync();
    if (!status.ok()) {
      std::fprintf(stderr, "%s: cannot write %s: %s\n", kCommand, scores_path.c_str(),
                   status.message());
      return 1;
    }
    status = write_checkpoint(checkpoint_file, *agent, run.protocol, task_fields, task_field_count);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: checkpoint: %s\n", kCommand, status.message());
      return 1;
    }
    if (interactive) {
      std::printf(
          "\r\033[Kepoch %lld/%lld  test %s  score %lld  loss %.5f  eps %.3f  target updates "
          "%lld  %.0f steps/s\n",
          static_cast<long long>(result.epoch), static_cast<long long>(options.epochs),
          result.test_success ? "success" : "fail   ", static_cast<long long>(result.score),
          static_cast<double>(result.mean_loss), static_cast<double>(result.epsilon),
          static_cast<long long>(result.target_updates),
          static_cast<double>(options.protocol.steps_per_epoch) / seconds);
      std::fflush(stdout);
    }
  }
  if (interactive && run.interrupted) std::printf("\n");
  if (run.interrupted) {
    status = write_checkpoint(checkpoint_file, *agent, run.protocol, task_fields, task_field_count);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: checkpoint: %s\n", kCommand, status.message());
      return 1;
    }
  }
  run.heap_after_startup = heap_guard::allocations_since_startup();
  run.high_water = arena.high_water();
  run.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  status = scores.close();  // scores.csv closed before the summary is written
  if (!status.ok()) {
    std::fprintf(stderr, "%s: cannot write %s: %s\n", kCommand, scores_path.c_str(),
                 status.message());
    return 1;
  }
  kernels::set_parallel_runner(nullptr);
  if (!write_summary(summary_path, run)) {
    std::fprintf(stderr, "%s: cannot write %s\n", kCommand, summary_path.c_str());
    return 1;
  }
  if (!options.quiet) {
    std::printf(
        "%s: score %lld after %lld epochs; %llu heap allocations after startup; arena "
        "high-water %s B of %s B planned; %s\n",
        run.interrupted ? "interrupted" : "done", static_cast<long long>(run.protocol.score),
        static_cast<long long>(run.protocol.epoch),
        static_cast<unsigned long long>(run.heap_after_startup), grouped(run.high_water).text,
        grouped(run.planned).text, out_dir.c_str());
  }
  return run.interrupted ? 130 : 0;
}

}  // namespace rls::sim
