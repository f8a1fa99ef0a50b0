// The steps of `rlshape-sim train` from the bound agent on: the resumed run's state, scores.csv,
// P's training, the epochs with their rows and checkpoints, and the report.
#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "kernels/kernel_table.h"
#include "models/protocol.h"
#include "runtime/host/heap_guard.h"
#include "tools/common/files.h"
#include "tools/sim/train_progress.h"
#include "tools/sim/train_run_folder.h"
#include "tools/sim/train_steps.h"

namespace rls::tools::sim::train {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) {
  g_stop = 1;
}

Status write_checkpoint(const char* path, const models::Agent& agent,
                        const models::ProtocolState& protocol,
                        const models::CheckpointField* fields, int field_count) {
  AtomicFileWriter writer;
  RLS_RETURN_IF_ERROR(writer.open(path));
  RLS_RETURN_IF_ERROR(models::save_checkpoint(agent, protocol, fields, field_count, writer));
  return writer.commit();
}

// The finished epoch's row in scores.csv, then its checkpoint.
int record_epoch(const CommandLine& line, const Machine& m, AppendFileWriter& scores,
                 const RunRecord& run, const models::EpochResult& result, double seconds) {
  char row[512];
  const int length = std::snprintf(
      row, sizeof(row), "%lld,%d,%lld,%lld,%lld,%lld,%.6g,%.4f,%.3f\n",
      static_cast<long long>(result.epoch), result.test_success ? 1 : 0,
      static_cast<long long>(result.score), static_cast<long long>(result.env_steps),
      static_cast<long long>(result.grad_steps), static_cast<long long>(result.target_updates),
      static_cast<double>(result.mean_loss), static_cast<double>(result.epsilon), seconds);
  // The row is synced before the checkpoint of its epoch is written: after a crash (or a lost
  // write-back) the checkpoint is never ahead of the scores, which --resume relies on.
  Status status = scores.write(row, static_cast<size_t>(length));
  if (status.ok()) status = scores.sync();
  if (!status.ok()) {
    return fail(1, "cannot write %s: %s", line.scores_path.c_str(), status.message());
  }
  status = write_checkpoint(line.checkpoint_path.c_str(), *m.agent, run.protocol,
                            m.task_fields.data(), static_cast<int>(m.task_fields.size()));
  if (!status.ok()) return fail(1, "checkpoint: %s", status.message());
  return kGoOn;
}

}  // namespace

// A resumed run's state from its checkpoint, its scores cut back to match, and P's report.
int restore_checkpoint(const CommandLine& line, Machine& m, RunRecord* run) {
  FileReader reader;
  Status status = reader.open(line.checkpoint_path.c_str());
  if (status.ok()) {
    status = models::load_checkpoint(*m.agent, &run->protocol, m.task_fields.data(),
                                     static_cast<int>(m.task_fields.size()), reader);
  }
  if (!status.ok()) return fail(1, "--resume: %s", status.message());
  // Without save/restore the episode in flight starts again (models::run_epoch); said in the
  // summary, since the run is then not the one that never stopped.
  run->episode_restarted = run->protocol.step_in_epoch > 0 && !m.task->restores_state();
  status = truncate_scores(line.scores_path, run->protocol.epoch);
  if (!status.ok()) {
    return fail(1, "--resume: cannot rewrite %s: %s", line.scores_path.c_str(), status.message());
  }
  // P was trained by the run's first process, not this one: its report comes back from the
  // summary that process (or the last resumed one) wrote, before this run rewrites it.
  if (models::uses_potential(line.options.agent)) {
    run->potential_reported = read_summary_potential(line.summary_path, &run->potential);
  }
  return kGoOn;
}

// scores.csv goes through the runtime's file layer (not stdio, whose write errors it ignored: a
// row lost to a full disk went unnoticed, and the checkpoint after it made the loss permanent),
// one write call per row, with no buffer to allocate after startup.
int open_scores(const CommandLine& line, AppendFileWriter* scores) {
  const bool resume = line.options.resume;
  Status status =
      scores->open(line.scores_path.c_str(),
                   resume ? AppendFileWriter::Mode::kAppend : AppendFileWriter::Mode::kTruncate);
  if (status.ok() && !resume) {
    static constexpr char kHeader[] =
        "epoch,test_success,score,env_steps,grad_steps,target_updates,mean_loss,epsilon,"
        "seconds\n";
    status = scores->write(kHeader, sizeof(kHeader) - 1);
  }
  if (!status.ok()) {
    return fail(1, "cannot write %s: %s", line.scores_path.c_str(), status.message());
  }
  return kGoOn;
}

void print_run_header(const RunOptions& options, const Plan& plan) {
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

// P trained on the teacher's demonstrations, or on the recorded ones of --demos.
int train_potential(const CommandLine& line, const DemoFolder& demos, Machine& m, RunRecord* run) {
  const RunOptions& options = line.options;
  models::Agent& agent = *m.agent;
  int32_t count = 0;
  Status status;
  // At K = 1 there is no episode_starts block (null): P needs no history.
  uint8_t* starts = agent.demonstration_episode_starts();
  if (options.demos.empty()) {
    status = m.task->collect_demonstrations(options.demo_episodes, agent.demonstration_frames(),
                                            agent.demonstration_actions(), starts,
                                            options.agent.max_demonstrations, &count);
  } else {
    status = load_demo_folder(demos, options.agent.actions, agent.demonstration_frames(),
                              agent.demonstration_actions(), options.agent.max_demonstrations);
    if (status.ok() && starts != nullptr) {
      status = load_demo_episode_starts(demos, starts, options.agent.max_demonstrations);
    }
    count = static_cast<int32_t>(demos.pairs);
    if (!status.ok()) return fail(1, "--demos %s: %s", demos.dir, status.message());
  }
  if (status.ok()) status = m.task->fault();
  if (status.ok()) status = agent.train_potential(count, &run->potential);
  if (!status.ok()) return fail(1, "%s", status.message());
  run->potential_reported = true;
  if (!options.quiet) {
    std::printf("P trained on %d %s pairs: loss %.6f, %s agreement %.1f%%\n",
                run->potential.samples, options.demos.empty() ? "demonstration" : "recorded",
                static_cast<double>(run->potential.final_loss),
                options.demos.empty() ? "teacher" : "recorded-action",
                100.0 * static_cast<double>(run->potential.teacher_agreement));
    std::fflush(stdout);
  }
  return kGoOn;
}

void stop_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

// Epochs until the asked-for count or a stop signal; an interrupted run checkpoints where it
// stopped, so --resume continues mid-epoch.
int train_epochs(CommandLine& line, Machine& m, AppendFileWriter& scores, RunRecord* run) {
  RunOptions& options = line.options;
  auto epoch_started = std::chrono::steady_clock::now();
  // The progress line is for people at a terminal; logs and pipes get only the summary lines.
  const bool interactive = !options.quiet && ::isatty(STDOUT_FILENO) == 1;
  Progress progress{&options, &run->protocol, m.agent.get(), epoch_started,
                    m.agent->counters().env_steps};
  if (interactive) {
    options.protocol.on_progress = print_progress;
    options.protocol.progress_context = &progress;
    options.protocol.progress_every = 100;
  }
  // A failing external program raises the stop flag; its epoch is then dropped, not checkpointed,
  // so the last checkpoint stays the last good one.
  m.task->set_stop_flag(&g_stop);
  while (run->protocol.epoch < options.epochs) {
    models::EpochResult result;
    const int64_t done = run->protocol.epoch;
    const Status status = models::run_epoch(*m.agent, m.task->environment(), options.protocol,
                                            run->protocol, &g_stop, &result);
    const Status fault = m.task->fault();
    if (!fault.ok()) {
      return fail(1, "epoch %lld: %s; checkpoint %s", static_cast<long long>(done + 1),
                  fault.message(), done > 0 ? "of the epoch before kept" : "none yet");
    }
    if (!status.ok()) {
      return fail(1, "epoch %lld: %s", static_cast<long long>(run->protocol.epoch + 1),
                  status.message());
    }
    if (result.interrupted) {
      run->interrupted = true;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - epoch_started).count();
    epoch_started = now;
    const int code = record_epoch(line, m, scores, *run, result, seconds);
    if (code != kGoOn) return code;
    if (interactive) print_epoch_line(result, options, seconds);
  }
  if (interactive && run->interrupted) std::printf("\n");
  if (run->interrupted) {
    const Status status =
        write_checkpoint(line.checkpoint_path.c_str(), *m.agent, run->protocol,
                         m.task_fields.data(), static_cast<int>(m.task_fields.size()));
    if (!status.ok()) return fail(1, "checkpoint: %s", status.message());
  }
  return kGoOn;
}

// scores.csv closed, summary.json written, the last line; 130 for a run a signal stopped.
int write_report(const CommandLine& line, Machine& m, AppendFileWriter& scores, RunRecord& run,
                 std::chrono::steady_clock::time_point started) {
  run.heap_after_startup = heap_guard::allocations_since_startup();
  run.high_water = m.arena.high_water();
  run.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const Status status = scores.close();  // scores.csv closed before the summary is written
  if (!status.ok()) {
    return fail(1, "cannot write %s: %s", line.scores_path.c_str(), status.message());
  }
  kernels::set_parallel_runner(nullptr);
  m.runner.registered = false;
  if (!write_summary(line.summary_path, run)) {
    return fail(1, "cannot write %s", line.summary_path.c_str());
  }
  if (!line.options.quiet) {
    std::printf(
        "%s: score %lld after %lld epochs; %llu heap allocations after startup; arena "
        "high-water %s B of %s B planned; %s\n",
        run.interrupted ? "interrupted" : "done", static_cast<long long>(run.protocol.score),
        static_cast<long long>(run.protocol.epoch),
        static_cast<unsigned long long>(run.heap_after_startup), grouped(run.high_water).text,
        grouped(run.planned).text, line.out_dir.c_str());
  }
  return run.interrupted ? 130 : 0;
}

}  // namespace rls::tools::sim::train
