// `rlshape-sim train --algo a3c`: the run folder as for A2C (args, scores.csv with A2C's columns,
// summary.json naming a3c), the learner, the main task (demonstrations, test sessions) and one
// task per learner in one arena of the plan's size (tools/sim/a3c_plan.h), the learner threads
// started before startup ends, then epochs of the paper's protocol. No kernel pool: each learner
// runs its kernels on its own thread.
#include <csignal>
#include <cstdio>
#include <sstream>

#include "kernels/kernel_table.h"
#include "models/a3c.h"
#include "models/a3c_checkpoint.h"
#include "models/a3c_protocol.h"
#include "runtime/host/heap_guard.h"
#include "tools/common/files.h"
#include "tools/sim/a3c_plan.h"
#include "tools/sim/actor_critic_rows.h"
#include "tools/sim/run_summary.h"
#include "tools/sim/train_run_folder.h"
#include "tools/sim/train_steps.h"

namespace rls::tools::sim::train {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_a3c_stop_signal(int) {
  g_stop = 1;
}

struct A3cMachine {
  std::unique_ptr<Task> task;  // demonstrations and test sessions
  Plan plan;
  std::unique_ptr<void, decltype(&std::free)> region{nullptr, &std::free};
  Arena arena;
  // Declared before the learner, so destroyed after it: its threads stop before their tasks go.
  std::unique_ptr<A3cTasks> learner_tasks;
  std::unique_ptr<models::A3c> learner;
  std::vector<models::CheckpointField> task_fields;
};

Status write_a3c_checkpoint(const CommandLine& line, A3cMachine& m,
                            const models::A2cProtocolState& state) {
  AtomicFileWriter writer;
  RLS_RETURN_IF_ERROR(writer.open(line.checkpoint_path.c_str()));
  RLS_RETURN_IF_ERROR(models::save_a3c_checkpoint(*m.learner, state, m.task_fields.data(),
                                                  static_cast<int>(m.task_fields.size()), writer));
  return writer.commit();
}

int restore(const CommandLine& line, A3cMachine& m, models::A2cProtocolState* state,
            models::PotentialReport* potential, bool* potential_reported) {
  FileReader reader;
  Status status = reader.open(line.checkpoint_path.c_str());
  if (status.ok()) {
    status = models::load_a3c_checkpoint(*m.learner, state, m.task_fields.data(),
                                         static_cast<int>(m.task_fields.size()), reader);
  }
  if (!status.ok()) return fail(1, "--resume: %s", status.message());
  status = truncate_scores(line.scores_path, state->epoch);
  if (!status.ok()) {
    return fail(1, "--resume: cannot rewrite %s: %s", line.scores_path.c_str(), status.message());
  }
  if (line.options.a2c.shaping) {
    *potential_reported = read_summary_potential(line.summary_path, potential);
  }
  return kGoOn;
}

int build(const RunOptions& options, A3cMachine* m) {
  kernels::set_parallel_runner(nullptr);
  int code = create_task(options, &m->task);
  if (code != kGoOn) return code;
  plan_a3c_run(options.a2c, *m->task, m->plan);
  code = take_region(m->plan, &m->region, &m->arena);
  if (code != kGoOn) return code;
  m->learner = std::make_unique<models::A3c>();
  m->learner_tasks = std::make_unique<A3cTasks>();
  Status status = m->learner->bind(options.a2c, m->arena);
  if (status.ok()) status = m->task->bind(m->arena);
  if (status.ok()) {
    status = bind_a3c_tasks(options.task, options.a2c.actors, a3c_task_bytes(*m->task), m->arena,
                            m->learner_tasks.get());
  }
  if (status.ok()) {
    Environment* envs[models::kMaxA3cLearners];
    for (int i = 0; i < options.a2c.actors; ++i)
      envs[i] = &m->learner_tasks->tasks[i]->environment();
    status = m->learner->initialise(envs, m->task->environment());
  }
  if (status.ok()) status = m->task->fault();
  if (!status.ok()) return fail(1, "%s", status.message());
  m->task_fields = checkpoint_task_fields(options);
  return kGoOn;
}

int train_potential(const RunOptions& options, const DemoFolder& demos, A3cMachine& m,
                    models::PotentialReport* report) {
  models::A3c& learner = *m.learner;
  const int32_t room = options.a2c.max_demonstrations;
  uint8_t* starts = learner.demonstration_episode_starts();
  int32_t count = 0;
  Status status;
  if (options.demos.empty()) {
    status = m.task->collect_demonstrations(options.demo_episodes, learner.demonstration_frames(),
                                            learner.demonstration_actions(), starts, room, &count);
  } else {
    status = load_demo_folder(demos, options.a2c.actions, learner.demonstration_frames(),
                              learner.demonstration_actions(), room);
    if (status.ok() && starts != nullptr) status = load_demo_episode_starts(demos, starts, room);
    count = static_cast<int32_t>(demos.pairs);
    if (!status.ok()) return fail(1, "--demos %s: %s", demos.dir, status.message());
  }
  if (status.ok()) status = learner.train_potential(count, report);
  if (!status.ok()) return fail(1, "%s", status.message());
  if (!options.quiet) {
    std::printf("P trained on %d %s pairs: loss %.6f, agreement %.1f%%\n", report->samples,
                options.demos.empty() ? "demonstration" : "recorded",
                static_cast<double>(report->final_loss),
                100.0 * static_cast<double>(report->teacher_agreement));
    std::fflush(stdout);
  }
  return kGoOn;
}

struct A3cOutcome {
  bool interrupted = false;
  uint64_t heap_after_startup = 0;
  double wall_seconds = 0;
};

bool write_a3c_summary(const CommandLine& line, const A3cMachine& m,
                       const models::A2cProtocolState& state, const models::PotentialReport* p,
                       const A3cOutcome& outcome) {
  const RunOptions& o = line.options;
  const models::A2cConfig& c = o.a2c;
  const models::A2cCounters& counters = m.learner->counters();
  const models::A3cLockCost cost = m.learner->lock_cost();
  std::ostringstream json;
  json.precision(9);
  json << "{\n  \"algo\": \"a3c\",\n"
       << "  \"bit_reproducible\": false,\n"
       << summary_task_fields(o, false) << "  \"history\": " << c.history << ",\n"
       << "  \"shaping\": " << (c.shaping ? "true" : "false") << ",\n"
       << "  \"actors\": " << c.actors << ",\n"
       << "  \"rollout\": " << c.rollout << ",\n"
       << "  \"gamma\": " << real_text(c.gamma) << ",\n"
       << "  \"value_coef\": " << real_text(c.loss.value_coef) << ",\n"
       << "  \"entropy_coef\": " << real_text(c.loss.entropy_coef) << ",\n"
       << "  \"max_grad_norm\": " << real_text(c.max_grad_norm) << ",\n"
       << "  \"advantage_norm\": " << (c.loss.normalise_advantage ? "true" : "false") << ",\n"
       << "  \"optimizer\": \"shared-centred-rmsprop\",\n"
       << "  \"learning_rate\": " << real_text(c.optimizer.learning_rate) << ",\n"
       << "  \"rmsprop_rho\": " << real_text(c.optimizer.rho) << ",\n"
       << "  \"rmsprop_epsilon\": " << real_text(c.optimizer.epsilon) << ",\n"
       << "  \"epochs\": " << o.epochs << ",\n"
       << "  \"steps_per_epoch\": " << o.protocol.steps_per_epoch << ",\n"
       << "  \"test_steps\": " << o.protocol.test_steps << ",\n"
       << "  \"seed\": " << c.seed << ",\n"
       << "  \"epochs_completed\": " << state.epoch << ",\n"
       << "  \"final_score\": " << state.score << ",\n"
       << "  \"final_sampled_score\": " << state.sampled_score << ",\n"
       << "  \"first_success_epoch\": ";
  if (state.first_success_epoch < 0) {
    json << "null";
  } else {
    json << state.first_success_epoch;
  }
  json << ",\n"
       << "  \"env_steps\": " << counters.env_steps << ",\n"
       << "  \"updates\": " << counters.updates << ",\n"
       << "  \"episodes\": " << counters.episodes << ",\n"
       << "  \"lock_acquisitions\": " << cost.acquisitions << ",\n"
       << "  \"lock_contended\": " << cost.contended << ",\n"
       << "  \"lock_wait_seconds\": " << cost.wait_seconds << ",\n"
       << "  \"learner_busy_seconds\": " << cost.busy_seconds << ",\n";
  if (p != nullptr) {
    json << "  \"p_final_loss\": " << real_text(p->final_loss) << ",\n"
         << "  \"p_teacher_agreement\": " << real_text(p->teacher_agreement) << ",\n"
         << "  \"p_samples\": " << p->samples << ",\n";
  }
  json << summary_resource_fields(o, m.plan.total_bytes(), m.arena.high_water(),
                                  outcome.heap_after_startup)
       << "  \"wall_seconds\": " << outcome.wall_seconds << ",\n"
       << "  \"resumed\": " << (o.resume ? "true" : "false") << ",\n"
       << "  \"interrupted\": " << (outcome.interrupted ? "true" : "false") << "\n}\n";
  return write_text_atomically(line.summary_path, json.str()).ok();
}

// The epochs, each row synced before its checkpoint; a stop checkpoints where the learners paused.
int run_epochs(const CommandLine& line, A3cMachine& m, AppendFileWriter& scores,
               models::A2cProtocolState& state, A3cOutcome* outcome) {
  const RunOptions& options = line.options;
  auto epoch_started = std::chrono::steady_clock::now();
  while (state.epoch < options.epochs) {
    models::A2cEpochResult result;
    const Status status =
        models::run_a3c_epoch(*m.learner, options.protocol, state, &g_stop, &result);
    if (!status.ok()) {
      return fail(1, "epoch %lld: %s", static_cast<long long>(state.epoch + 1), status.message());
    }
    if (result.interrupted) {
      outcome->interrupted = true;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - epoch_started).count();
    epoch_started = now;
    const int code = write_row(line, scores, result, seconds);
    if (code != kGoOn) return code;
    const Status saved = write_a3c_checkpoint(line, m, state);
    if (!saved.ok()) return fail(1, "checkpoint: %s", saved.message());
  }
  if (outcome->interrupted) {
    const Status saved = write_a3c_checkpoint(line, m, state);
    if (!saved.ok()) return fail(1, "checkpoint: %s", saved.message());
  }
  return kGoOn;
}

}  // namespace

int train_a3c(CommandLine& line, const DemoFolder& demos,
              std::chrono::steady_clock::time_point started) {
  const RunOptions& options = line.options;
  A3cMachine m;
  int code = build(options, &m);
  if (code != kGoOn) return code;
  models::A2cProtocolState state;
  models::PotentialReport potential;
  bool potential_reported = false;
  if (options.resume) {
    code = restore(line, m, &state, &potential, &potential_reported);
    if (code != kGoOn) return code;
  }
  AppendFileWriter scores;
  code = open_a2c_scores(line, &scores);
  if (code != kGoOn) return code;
  if (!options.quiet) {
    std::printf(
        "rlshape-sim train: %s, a3c with %d learner threads, rollouts of %d, shaping %s, %lld "
        "epochs of %lld steps, seed %llu (asynchronous: not bit-reproducible)\n",
        task_description(options.task).c_str(), options.a2c.actors, options.a2c.rollout,
        options.a2c.shaping ? "on" : "off", static_cast<long long>(options.epochs),
        static_cast<long long>(options.protocol.steps_per_epoch),
        static_cast<unsigned long long>(options.a2c.seed));
    std::printf("arena %s B planned in %d blocks (%s B a learner); kernels %s\n",
                grouped(m.plan.total_bytes()).text, m.plan.block_count(),
                grouped(models::A3c::learner_bytes(options.a2c)).text,
                kernels::kernel_path_name(kernels::active_kernel_path()));
    std::fflush(stdout);
  }
  std::signal(SIGINT, on_a3c_stop_signal);
  std::signal(SIGTERM, on_a3c_stop_signal);
  const Status threads = m.learner->start_threads();
  if (!threads.ok()) return fail(1, "%s", threads.message());
  heap_guard::mark_startup_done();

  if (options.a2c.shaping && !options.resume) {
    code = train_potential(options, demos, m, &potential);
    if (code != kGoOn) return code;
    potential_reported = true;
  }
  A3cOutcome outcome;
  code = run_epochs(line, m, scores, state, &outcome);
  if (code != kGoOn) return code;
  outcome.heap_after_startup = heap_guard::allocations_since_startup();
  const Status closed = scores.close();
  if (!closed.ok()) {
    return fail(1, "cannot write %s: %s", line.scores_path.c_str(), closed.message());
  }
  outcome.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!write_a3c_summary(line, m, state, potential_reported ? &potential : nullptr, outcome)) {
    return fail(1, "cannot write %s", line.summary_path.c_str());
  }
  if (!options.quiet) {
    const models::A3cLockCost cost = m.learner->lock_cost();
    std::printf(
        "locks: %lld taken, %lld found taken, %.3f s waited of %.3f s in rollouts (%.2f%%)\n",
        static_cast<long long>(cost.acquisitions), static_cast<long long>(cost.contended),
        cost.wait_seconds, cost.busy_seconds,
        cost.busy_seconds > 0 ? 100.0 * cost.wait_seconds / cost.busy_seconds : 0.0);
    std::printf(
        "%s: score %lld (sampled %lld) after %lld epochs; %llu heap allocations after startup; "
        "arena high-water %s B of %s B planned; %s\n",
        outcome.interrupted ? "interrupted" : "done", static_cast<long long>(state.score),
        static_cast<long long>(state.sampled_score), static_cast<long long>(state.epoch),
        static_cast<unsigned long long>(outcome.heap_after_startup),
        grouped(m.arena.high_water()).text, grouped(m.plan.total_bytes()).text,
        line.out_dir.c_str());
  }
  return outcome.interrupted ? 130 : 0;
}

}  // namespace rls::tools::sim::train
