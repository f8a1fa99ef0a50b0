// rlshape-sim aliasing: how far a history of K frames tells the task's states apart, for each K
// of a list (tools/sim/history_aliasing.h): one table row per K, the teacher's routes from every
// state and a random walk from the start.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "models/layer_table.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"
#include "tools/sim/history_aliasing.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim aliasing";

// "1,2,4,8" to its values, each in 1..kMaxHistory.
bool parse_histories(const Flags& flags, std::vector<int>* out) {
  const std::string text = flags.text("history", "1,2,4,8");
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos ||
        item.size() > 1 || std::stoi(item) < 1 || std::stoi(item) > models::layers::kMaxHistory) {
      return flags.error("history", "'" + text + "' is not a comma list of frames in 1..8");
    }
    out->push_back(std::stoi(item));
  }
  if (out->empty()) return flags.error("history", "needs at least one K");
  return true;
}

std::string percent(int64_t part, int64_t whole) {
  char text[32];
  std::snprintf(text, sizeof text, "%lld (%.1f%%)", static_cast<long long>(part),
                whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0);
  return text;
}

}  // namespace

int aliasing_main(int argc, char** argv) {
  std::vector<FlagSpec> specs = task_flag_specs();
  specs.push_back(
      {"history", "LIST", "frames of history to measure, a comma list (default 1,2,4,8)"});
  specs.push_back({"walk-steps", "N", "random-walk steps from the start (default 100000)"});
  specs.push_back(
      {"episode-steps", "N", "steps after which the walk starts over (default 2500, an epoch)"});
  specs.push_back({"seed", "S", "the walk's random seed (default 1)"});
  Flags flags(kCommand, specs);
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(
        stdout,
        ("rlshape-sim aliasing [--task " + chosen_state_task_choices() +
         "] [--grid N | --map FILE|NAME] [--wall-tags on|off] [--history 1,2,4,8] "
         "[--walk-steps N] [--seed S]")
            .c_str(),
        "How far the last K frames tell the task's states apart: the stacks an agent of history K "
        "sees along the teacher's route from every state and along a random walk from the start, "
        "as training builds them (an episode's first frame fills the history). A visit is "
        "shared when another state shows the same stack, conflicting when a state where the "
        "teacher acts otherwise does.");
    std::printf("\n%s", builtin_map_help().c_str());
    return 0;
  }
  TaskChoice choice;
  std::vector<int> histories;
  int64_t walk_steps = 0, episode_steps = 0, seed = 0;
  if (!read_task_choice(flags, &choice) || !parse_histories(flags, &histories) ||
      !flags.integer("walk-steps", 0, 100000000, 100000, &walk_steps) ||
      !flags.integer("episode-steps", 1, 100000000, 2500, &episode_steps) ||
      !flags.integer("seed", 0, INT64_MAX, 1, &seed)) {
    return 2;
  }
  if (!choice.task->states_can_be_chosen) {
    std::fprintf(stderr,
                 "rlshape-sim aliasing: --task %s: its states cannot be visited one by one; "
                 "aliasing needs %s\n",
                 choice.task->name, chosen_state_task_choices().c_str());
    return 2;
  }
  auto task = std::make_unique<Task>();
  Status status = task->create(choice);
  Plan plan;
  if (status.ok()) {
    task->plan(plan);
    status = plan.status();
  }
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  if (status.ok()) status = task->bind(arena);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 2;
  }
  std::printf("%s: %s, random walk of %lld steps (seed %lld, episodes of at most %lld)\n\n",
              kCommand, task_description(choice).c_str(), static_cast<long long>(walk_steps),
              static_cast<long long>(seed), static_cast<long long>(episode_steps));
  std::printf(
      "| K | routes: visits | distinct stacks | shared | conflicting | walk: distinct stacks | "
      "shared | conflicting |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  AliasingReport report;
  for (const int k : histories) {
    status = measure_stack_aliasing(*task, k, walk_steps, episode_steps,
                                    static_cast<uint64_t>(seed), &report);
    if (!status.ok()) {
      std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
      return 1;
    }
    std::printf("| %d | %lld | %lld | %s | %s | %lld | %s | %s |\n", k,
                static_cast<long long>(report.routes.visits),
                static_cast<long long>(report.routes.distinct),
                percent(report.routes.shared, report.routes.visits).c_str(),
                percent(report.routes.conflicting, report.routes.visits).c_str(),
                static_cast<long long>(report.walk.distinct),
                percent(report.walk.shared, report.walk.visits).c_str(),
                percent(report.walk.conflicting, report.walk.visits).c_str());
  }
  std::printf("\n%d states, %lld distinct views\n", report.states,
              static_cast<long long>(report.distinct_views));
  return 0;
}

}  // namespace rls::tools::sim
