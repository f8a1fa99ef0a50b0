// rlshape-sim eval: a greedy test session on a task with an exported weight file (rlsw, f32 or
// int8), run by the same InferenceNetwork the firmware uses, weights read in place. --dump-q
// prints Q for every state as CSV; --reference FILE runs a second file over every state and
// reports how often the greedy actions agree and the largest |Q difference| (int8 against f32).
// A file of K > 1 frames of history has no Q for a state alone: the test session runs through the
// network's own history, and --dump-q and --reference go over the stacks of two walks instead
// (the teacher's route and a seeded random walk, tools/common/task_stacks.h). --from RUN_DIR
// evaluates a training run directly: its acting network (a DQN run's Q, an A2C or A3C run's pi)
// as the f32 file rlshape-export would write, on the task the run trained on.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "models/export/rlsw_writer.h"
#include "models/inference_network.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/weight_file.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/run_loader.h"
#include "tools/common/task.h"
#include "tools/common/task_stacks.h"
#include "tools/sim/commands.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim eval";
// The task list is the registry's (task_choices()).
std::string usage() {
  return "rlshape-sim eval --weights FILE [--task " + task_choices() +
         "] [--grid N | --map FILE|NAME | --env-cmd \"PROGRAM ARGS\"] [--test-steps S] [--dump-q] "
         "[--reference FILE] [--walk-steps N]\n"
         "       rlshape-sim eval --from RUN_DIR [--test-steps S] [--dump-q] [--reference FILE] "
         "[--walk-steps N]";
}

// One weight file, validated, with its network bound to its own arena of exactly the planned size.
struct LoadedNet {
  std::vector<uint8_t> bytes;  // operator new aligns to 16: enough for in-place floats
  WeightFile file;
  Plan plan;
  std::unique_ptr<void, decltype(&std::free)> region{nullptr, &std::free};
  Arena arena;
  models::InferenceNetwork net;
};

// `out->bytes` as a weight file, named `path` in the errors.
bool open_bytes(const std::string& path, LoadedNet* out) {
  Status status = WeightFile::open(out->bytes.data(), out->bytes.size(), &out->file);
  if (status.ok()) status = models::InferenceNetwork::check(out->file);
  if (status.ok()) {
    models::InferenceNetwork::plan(out->file, "eval", out->plan);
    status = out->plan.status();
  }
  if (status.ok()) {
    const size_t bytes = (out->plan.total_bytes() + 63) / 64 * 64;
    out->region.reset(std::aligned_alloc(64, bytes));
    if (!out->region) status = Status::Error(StatusCode::kOutOfMemory, "cannot allocate the arena");
  }
  if (status.ok()) {
    out->arena = Arena(out->region.get(), out->plan.total_bytes());
    status = out->net.bind(out->file, "eval", out->arena);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s: %s\n", kCommand, path.c_str(), status.message());
    return false;
  }
  return true;
}

bool load(const std::string& path, LoadedNet* out) {
  std::string error;
  if (!read_whole_file(path, &out->bytes, &error)) {
    std::fprintf(stderr, "%s: %s\n", kCommand, error.c_str());
    return false;
  }
  return open_bytes(path, out);
}

// What the command line asks for, checked.
struct EvalOptions {
  TaskChoice choice;
  int64_t test_steps = 0;
  std::string weights;  // the file, or with --from "RUN_DIR (pi)"
  // --from: the run's acting network as an f32 rlsw file, built in memory.
  bool from_run = false;
  std::vector<uint8_t> run_bytes;
  bool has_reference = false;
  std::string reference;
  bool dump = false;       // --dump-q: stdout is the CSV alone, the report goes to stderr
  int64_t walk_steps = 0;  // K > 1: the random walk's steps (0: the task's state count, <= 1,024)
};

// The task and the networks, ready to run.
struct EvalSetup {
  // No caches: every state is rendered as it is observed, as a controller without the memory
  // for them would.
  std::unique_ptr<Task> task;
  // --task external only: the program's message buffers (the built-in tasks render uncached).
  std::vector<uint8_t> task_region;
  Arena task_arena;
  std::string where;  // the task as the report names it
  int32_t shortest = 0;
  std::unique_ptr<LoadedNet> net;
  std::unique_ptr<LoadedNet> reference;  // null without --reference
};

std::vector<FlagSpec> eval_flag_specs() {
  std::vector<FlagSpec> specs = task_flag_specs();
  const std::vector<FlagSpec> own = {
      {"weights", "FILE", "rlsw weight file of Q (rlshape-export; f32 or int8)"},
      {"from", "RUN_DIR",
       "instead of --weights: a training run's acting network (a DQN run's Q, an A2C or A3C "
       "run's pi) in f32, on the task the run trained on (no task flags)"},
      {"test-steps", "S", "greedy steps of the test session (default 100)"},
      {"dump-q", nullptr,
       "print state,q0,q1,... for every state (CSV on stdout; the state is the cell number, or "
       "the first-person state id 1 + 4 * (cell - 1) + heading)"},
      {"reference", "FILE", "compare with another file over every state"},
      {"walk-steps", "N",
       "files of K > 1 frames: steps of the random walk whose stacks --dump-q and --reference go "
       "over after the teacher's route (default the task's state count, at most 1,024)"},
  };
  specs.insert(specs.end(), own.begin(), own.end());
  return specs;
}

// --from: the run's acting network as the f32 rlsw file export writes, and its task. False after
// the error (exit 1: the run is unreadable or its network is not one eval runs).
bool read_run(const std::string& run_dir, EvalOptions* options, int* code) {
  *code = 1;
  tools::LoadedRun run;
  Status status = tools::load_run(run_dir, &run, kCommand);
  const bool actor_critic = is_actor_critic(run.algo);
  if (status.ok()) {
    status = models::build_rlsw(actor_critic ? run.pi.data() : run.q.data(), run.actions,
                                run.history, WeightDtype::kF32, &options->run_bytes);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return false;
  }
  options->choice = run.task;
  options->weights = run_dir + (actor_critic ? " (pi)" : " (Q)");
  return true;
}

// Parse: false with *code the exit code when the command ends here (help or bad usage).
bool parse_eval(int argc, char** argv, EvalOptions* options, int* code) {
  Flags flags(kCommand, eval_flag_specs());
  *code = 2;
  if (!flags.parse(argc, argv)) return false;
  if (flags.help_requested()) {
    flags.print_help(stdout, usage().c_str(),
                     "Runs a greedy test session from the start with an exported Q (or a "
                     "training run's, --from), as a robot controller would (weights in place, "
                     "batch 1). A file of K > 1 frames of "
                     "history (rlshape-sim train --history K) sees the last K frames: the test "
                     "session feeds it one frame a step and the network keeps the rest (an "
                     "episode's first frame fills all K); a state alone is then no input, so "
                     "--dump-q and --reference go over the stacks of the teacher's route and of a "
                     "seeded random walk of --walk-steps steps instead of every state.");
    *code = 0;
    return false;
  }
  if (flags.has("weights") == flags.has("from")) {
    std::fprintf(stderr, "%s: %s\n", kCommand,
                 flags.has("from") ? "--weights FILE and --from RUN_DIR exclude each other"
                                   : "--weights FILE is required (or --from RUN_DIR)");
    return false;
  }
  if (flags.has("from")) {
    for (const FlagSpec& spec : task_flag_specs()) {
      if (flags.has(spec.name)) {
        std::fprintf(stderr, "%s: --%s: --from reads the task from the run\n", kCommand, spec.name);
        return false;
      }
    }
  } else if (!read_task_choice(flags, &options->choice)) {
    return false;
  }
  if (!flags.integer("test-steps", 1, 100000000, 100, &options->test_steps)) return false;
  options->weights = flags.text("weights", "");
  options->from_run = flags.has("from");
  if (options->from_run && !read_run(flags.text("from", ""), options, code)) return false;
  options->has_reference = flags.has("reference");
  options->reference = flags.text("reference", "");
  options->dump = flags.has("dump-q");
  if (!flags.integer("walk-steps", 1, 1000000, 0, &options->walk_steps)) return false;
  return true;
}

// The task (2 when it cannot be made), then the networks (1 when a file is refused or does not
// fit the task). Returns 0 or the exit code after the error.
int prepare_eval(const EvalOptions& options, EvalSetup* setup) {
  const TaskChoice& choice = options.choice;
  setup->task = std::make_unique<Task>();
  Status status = setup->task->create(choice);
  if (!choice.task->states_can_be_chosen) {
    // No state of its can be chosen (an external program's), and its teacher's route (if any)
    // bounds the shortest; the program starts in bind().
    if (options.dump || options.has_reference) {
      std::fprintf(stderr, "%s: --%s goes over every state; --task %s has none to choose\n",
                   kCommand, options.dump ? "dump-q" : "reference", choice.task->name);
      return 2;
    }
    if (!choice.task->route_length(choice, &setup->shortest).ok()) setup->shortest = 0;
    Plan plan;
    setup->task->plan(plan);
    setup->task_region.resize(plan.total_bytes() + 64);
    setup->task_arena = Arena(setup->task_region.data(), setup->task_region.size());
    status = setup->task->bind(setup->task_arena);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
      return 1;
    }
  } else if (status.ok()) {
    status = teacher_route_length(choice, &setup->shortest);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }
  // "5x5" for the grid, as eval has always said; "the first-person rooms3 (7x7)" beyond it.
  setup->where = choice.task->where(choice);
  setup->net = std::make_unique<LoadedNet>();
  if (options.from_run) {
    setup->net->bytes = options.run_bytes;
    if (!open_bytes(options.weights, setup->net.get())) return 1;
  } else if (!load(options.weights, setup->net.get())) {
    return 1;
  }
  const int actions = setup->net->net.actions();
  const int task_actions = setup->task->environment().action_count();
  if (actions != task_actions) {
    std::fprintf(stderr, "%s: %s has %d actions, the %s has %d\n", kCommand,
                 options.weights.c_str(), actions, task_description(choice).c_str(), task_actions);
    return 1;
  }
  if (!options.has_reference) return 0;
  setup->reference = std::make_unique<LoadedNet>();
  if (!load(options.reference, setup->reference.get())) return 1;
  if (setup->reference->net.actions() != actions) {
    std::fprintf(stderr, "%s: --reference has %d actions, --weights %d\n", kCommand,
                 setup->reference->net.actions(), actions);
    return 1;
  }
  if (setup->reference->net.history() != setup->net->net.history()) {
    std::fprintf(stderr,
                 "%s: --reference has history %d, --weights history %d (frames per input)\n",
                 kCommand, setup->reference->net.history(), setup->net->net.history());
    return 1;
  }
  return 0;
}

// The test session of the paper's protocol, greedy from the start, and its line in the report.
// Returns 0 or 1 after the error; a failed test session is a result, not an error.
int run_test_session(const EvalOptions& options, const EvalSetup& setup, std::FILE* report) {
  Environment& env = setup.task->environment();
  models::InferenceNetwork& net = setup.net->net;
  const int actions = net.actions();
  std::vector<uint8_t> frame(kFrameBytes);
  std::vector<float> q(static_cast<size_t>(actions));
  env.reset();
  bool success = false;
  int64_t steps = 0;
  Status status;
  while (steps < options.test_steps && !success) {
    env.observe(frame.data());
    // The episode starts here: at K > 1 the first frame fills the network's history.
    status = net.forward(frame.data(), steps == 0, q.data());
    if (!status.ok()) break;
    const StepResult result = env.step(models::InferenceNetwork::greedy(q.data(), actions));
    ++steps;
    success = result.terminal;
  }
  if (status.ok()) status = setup.task->fault();
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }
  const std::string history =
      net.history() > 1 ? ", " + std::to_string(net.history()) + " frames of history" : "";
  std::fprintf(report,
               "%s: %s (%s, %d actions%s) on %s: test session %s in %lld steps (shortest %d); "
               "arena %s B\n",
               kCommand, options.weights.c_str(), weight_dtype_name(net.dtype()), actions,
               history.c_str(), setup.where.c_str(), success ? "success" : "fail",
               static_cast<long long>(steps), setup.shortest,
               grouped(setup.net->plan.total_bytes()).text);
  return 0;
}

void print_q_header(const char* first, int actions) {
  std::printf("%s", first);
  for (int a = 0; a < actions; ++a)
    std::printf(",q%d", a);
  std::printf("\n");
}

void print_q_row(int64_t state, const std::vector<float>& q) {
  std::printf("%lld", static_cast<long long>(state));
  for (float value : q)
    std::printf(",%.9g", static_cast<double>(value));
  std::printf("\n");
}

// Every state: its Q as CSV (--dump-q) and against the reference's (--reference), then the
// agreement line in the report. Returns 0 or 1 after the error.
int compare_states(const EvalOptions& options, const EvalSetup& setup, std::FILE* report) {
  Task& task = *setup.task;
  Environment& env = task.environment();
  const int actions = setup.net->net.actions();
  const bool dump = options.dump;
  LoadedNet* reference = setup.reference.get();
  if (dump) print_q_header(options.choice.task->state_label, actions);
  std::vector<uint8_t> frame(kFrameBytes);
  std::vector<float> q(static_cast<size_t>(actions));
  std::vector<float> q_ref(static_cast<size_t>(actions));
  int64_t agree = 0;
  int64_t states = 0;
  double max_diff = 0;
  for (int32_t i = 0; i < task.state_count(); ++i) {
    const int64_t cell = task.state(i);
    Status status = task.place_state(i);
    if (status.ok()) {
      env.observe(frame.data());
      status = setup.net->net.forward(frame.data(), q.data());
    }
    if (status.ok() && reference) status = reference->net.forward(frame.data(), q_ref.data());
    if (!status.ok()) {
      std::fprintf(stderr, "%s: state %lld: %s\n", kCommand, static_cast<long long>(cell),
                   status.message());
      return 1;
    }
    if (dump) print_q_row(cell, q);
    if (reference) {
      ++states;
      agree += models::InferenceNetwork::greedy(q.data(), actions) ==
               models::InferenceNetwork::greedy(q_ref.data(), actions);
      for (int a = 0; a < actions; ++a) {
        const double d = std::fabs(static_cast<double>(q[static_cast<size_t>(a)]) -
                                   static_cast<double>(q_ref[static_cast<size_t>(a)]));
        max_diff = d > max_diff ? d : max_diff;
      }
    }
  }
  if (reference) {
    std::fprintf(report,
                 "%s: against %s (%s): greedy action agrees on %lld of %lld states (%.2f%%), "
                 "max |dQ| %.6g\n",
                 kCommand, options.reference.c_str(), weight_dtype_name(reference->net.dtype()),
                 static_cast<long long>(agree), static_cast<long long>(states),
                 100.0 * static_cast<double>(agree) / static_cast<double>(states), max_diff);
  }
  return 0;
}

// K > 1: the stacks of the teacher's route and of a random walk, fed one frame a step through each
// network's own history (what a controller does), as CSV (--dump-q: walk,step,state,start,q...)
// and against the reference's. Returns 0 or 1 after the error.
int compare_walks(const EvalOptions& options, const EvalSetup& setup, std::FILE* report) {
  const int actions = setup.net->net.actions();
  LoadedNet* reference = setup.reference.get();
  int64_t steps = options.walk_steps;
  if (steps == 0) steps = std::min<int64_t>(setup.task->state_count(), 1024);
  tools::TaskWalk walk;
  Status status = tools::walk_task_choice(options.choice, static_cast<int>(steps),
                                          tools::kRandomWalkSeed, &walk);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }
  if (options.dump) print_q_header("walk,step,state,start", actions);
  std::vector<float> q(static_cast<size_t>(actions));
  std::vector<float> q_ref(static_cast<size_t>(actions));
  int64_t agree[2] = {0, 0};
  double max_diff = 0;
  for (int s = 0; s < walk.steps(); ++s) {
    const uint8_t* frame = walk.frames.data() + static_cast<size_t>(s) * kFrameBytes;
    const bool start = walk.episode_start[static_cast<size_t>(s)] != 0;
    status = setup.net->net.forward(frame, start, q.data());
    if (status.ok() && reference) status = reference->net.forward(frame, start, q_ref.data());
    if (!status.ok()) {
      std::fprintf(stderr, "%s: walk step %d: %s\n", kCommand, s, status.message());
      return 1;
    }
    const bool route = s < walk.route_steps;
    if (options.dump) {
      std::printf("%s,%d,%lld,%d", route ? "route" : "random", route ? s : s - walk.route_steps,
                  static_cast<long long>(walk.states[static_cast<size_t>(s)]), start ? 1 : 0);
      for (float value : q)
        std::printf(",%.9g", static_cast<double>(value));
      std::printf("\n");
    }
    if (!reference) continue;
    agree[route ? 0 : 1] += models::InferenceNetwork::greedy(q.data(), actions) ==
                            models::InferenceNetwork::greedy(q_ref.data(), actions);
    for (int a = 0; a < actions; ++a) {
      const double d = std::fabs(static_cast<double>(q[static_cast<size_t>(a)]) -
                                 static_cast<double>(q_ref[static_cast<size_t>(a)]));
      max_diff = d > max_diff ? d : max_diff;
    }
  }
  if (reference) {
    const int64_t total = walk.steps();
    std::fprintf(report,
                 "%s: against %s (%s): greedy action agrees on %lld of %lld stacks of %d frames "
                 "(%.2f%%: the teacher's route %lld of %d, a random walk %lld of %lld), max |dQ| "
                 "%.6g\n",
                 kCommand, options.reference.c_str(), weight_dtype_name(reference->net.dtype()),
                 static_cast<long long>(agree[0] + agree[1]), static_cast<long long>(total),
                 setup.net->net.history(),
                 100.0 * static_cast<double>(agree[0] + agree[1]) / static_cast<double>(total),
                 static_cast<long long>(agree[0]), walk.route_steps,
                 static_cast<long long>(agree[1]), static_cast<long long>(total - walk.route_steps),
                 max_diff);
  }
  return 0;
}

}  // namespace

int eval_main(int argc, char** argv) {
  EvalOptions options;
  int code = 0;
  if (!parse_eval(argc, argv, &options, &code)) return code;
  EvalSetup setup;
  code = prepare_eval(options, &setup);
  if (code != 0) return code;
  std::FILE* report = options.dump ? stderr : stdout;
  code = run_test_session(options, setup, report);
  if (code != 0 || !(options.dump || options.has_reference)) return code;
  if (setup.net->net.history() > 1) return compare_walks(options, setup, report);
  return compare_states(options, setup, report);
}

}  // namespace rls::tools::sim
