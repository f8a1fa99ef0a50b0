// rlshape-sim eval: a greedy test session on a task with an exported weight file (rlsw, f32 or
// int8), run by the same InferenceNetwork the firmware uses, weights read in place. --dump-q
// prints Q for every state as CSV; --reference FILE runs a second file over every state and
// reports how often the greedy actions agree and the largest |Q difference| (int8 against f32).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "models/inference_network.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/weight_file.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"

namespace rls::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim eval";
constexpr const char* kUsage =
    "rlshape-sim eval --weights FILE [--task grid|maze|first-person] [--grid N | --map FILE|NAME] "
    "[--test-steps S] [--dump-q] [--reference FILE]";

// One weight file, validated, with its network bound to its own arena of exactly the planned size.
struct LoadedNet {
  std::vector<uint8_t> bytes;  // operator new aligns to 16: enough for in-place floats
  WeightFile file;
  Plan plan;
  std::unique_ptr<void, decltype(&std::free)> region{nullptr, &std::free};
  Arena arena;
  models::InferenceNetwork net;
};

bool load(const std::string& path, LoadedNet* out) {
  std::string error;
  if (!read_whole_file(path, &out->bytes, &error)) {
    std::fprintf(stderr, "%s: %s\n", kCommand, error.c_str());
    return false;
  }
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

}  // namespace

int eval_main(int argc, char** argv) {
  std::vector<FlagSpec> specs = task_flag_specs();
  const std::vector<FlagSpec> own = {
      {"weights", "FILE", "rlsw weight file of Q (rlshape-export; f32 or int8)"},
      {"test-steps", "S", "greedy steps of the test session (default 100)"},
      {"dump-q", nullptr,
       "print state,q0,q1,... for every state (CSV on stdout; the state is the cell number, or "
       "the first-person state id 1 + 4 * (cell - 1) + heading)"},
      {"reference", "FILE", "compare with another file over every state"},
  };
  specs.insert(specs.end(), own.begin(), own.end());
  Flags flags(kCommand, specs);
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage,
                     "Runs a greedy test session from the start with an exported Q, as a robot "
                     "controller would (weights in place, batch 1).");
    return 0;
  }
  if (!flags.has("weights")) {
    std::fprintf(stderr, "%s: --weights FILE is required\n", kCommand);
    return 2;
  }
  int64_t test_steps = 0;
  TaskChoice choice;
  if (!read_task_choice(flags, &choice)) return 2;
  if (!flags.integer("test-steps", 1, 100000000, 100, &test_steps)) return 2;
  // No caches: every state is rendered as it is observed, as a controller without the memory
  // for them would.
  auto task = std::make_unique<Task>();
  Status status = task->create(choice);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }
  Environment& env = task->environment();
  // "5x5" for the grid, as eval has always said; "the first-person rooms3 (7x7)" beyond it.
  const std::string where =
      choice.kind == TaskKind::kGrid
          ? std::to_string(choice.grid.size) + "x" + std::to_string(choice.grid.size)
          : "the " + task_description(choice);
  int32_t shortest = 0;
  status = teacher_route_length(choice, &shortest);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }
  const std::string path = flags.text("weights", "");
  auto main_net = std::make_unique<LoadedNet>();
  if (!load(path, main_net.get())) return 1;
  models::InferenceNetwork& net = main_net->net;
  const int actions = net.actions();
  if (actions != env.action_count()) {
    std::fprintf(stderr, "%s: %s has %d actions, the %s has %d\n", kCommand, path.c_str(), actions,
                 task_description(choice).c_str(), env.action_count());
    return 1;
  }
  std::unique_ptr<LoadedNet> reference;
  if (flags.has("reference")) {
    reference = std::make_unique<LoadedNet>();
    if (!load(flags.text("reference", ""), reference.get())) return 1;
    if (reference->net.actions() != actions) {
      std::fprintf(stderr, "%s: --reference has %d actions, --weights %d\n", kCommand,
                   reference->net.actions(), actions);
      return 1;
    }
  }
  const bool dump = flags.has("dump-q");
  // With --dump-q, stdout is the CSV alone; the report goes to stderr.
  std::FILE* report = dump ? stderr : stdout;

  std::vector<uint8_t> frame(kFrameBytes);
  std::vector<float> q(static_cast<size_t>(actions));
  std::vector<float> q_ref(static_cast<size_t>(actions));

  // The test session of the paper's protocol: greedy from the start.
  env.reset();
  bool success = false;
  int64_t steps = 0;
  while (steps < test_steps && !success) {
    env.observe(frame.data());
    status = net.forward(frame.data(), q.data());
    if (!status.ok()) break;
    const StepResult result = env.step(models::InferenceNetwork::greedy(q.data(), actions));
    ++steps;
    success = result.terminal;
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }
  std::fprintf(report,
               "%s: %s (%s, %d actions) on %s: test session %s in %lld steps (shortest %d); "
               "arena %s B\n",
               kCommand, path.c_str(), weight_dtype_name(net.dtype()), actions, where.c_str(),
               success ? "success" : "fail", static_cast<long long>(steps), shortest,
               grouped(main_net->plan.total_bytes()).text);

  if (dump || reference) {
    if (dump) {
      std::printf(choice.kind == TaskKind::kFirstPerson ? "state" : "cell");
      for (int a = 0; a < actions; ++a)
        std::printf(",q%d", a);
      std::printf("\n");
    }
    int64_t agree = 0;
    int64_t states = 0;
    double max_diff = 0;
    for (int32_t i = 0; i < task->state_count(); ++i) {
      const int64_t cell = task->state(i);
      status = task->place_state(i);
      if (status.ok()) {
        env.observe(frame.data());
        status = net.forward(frame.data(), q.data());
      }
      if (status.ok() && reference) status = reference->net.forward(frame.data(), q_ref.data());
      if (!status.ok()) {
        std::fprintf(stderr, "%s: state %lld: %s\n", kCommand, static_cast<long long>(cell),
                     status.message());
        return 1;
      }
      if (dump) {
        std::printf("%lld", static_cast<long long>(cell));
        for (int a = 0; a < actions; ++a)
          std::printf(",%.9g", static_cast<double>(q[static_cast<size_t>(a)]));
        std::printf("\n");
      }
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
                   kCommand, flags.text("reference", "").c_str(),
                   weight_dtype_name(reference->net.dtype()), static_cast<long long>(agree),
                   static_cast<long long>(states),
                   100.0 * static_cast<double>(agree) / static_cast<double>(states), max_diff);
    }
  }
  return 0;  // a failed test session is a result, not an error
}

}  // namespace rls::sim
