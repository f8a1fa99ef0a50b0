// rlshape-sim record: the teacher's demonstrations written as a demonstration folder
// (frames.npy, actions.npy, episode_starts.npy), the format `train --demos` reads and np.load
// opens. Recorded from the same episodes train collects itself, so a run from the folder is the
// teacher's run.
#include <cstdio>
#include <string>
#include <vector>

#include <memory>

#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
#include "runtime/plan.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/run_dir.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"

namespace rls::tools::sim {

int record_main(int argc, char** argv) {
  constexpr const char* kCommand = "rlshape-sim record";
  std::vector<FlagSpec> specs = task_flag_specs();
  specs.push_back({"episodes", "E", "teacher episodes from the start (1..1000; default 5)"});
  specs.push_back({"out", "DIR",
                   "folder for frames.npy, actions.npy and episode_starts.npy (required; "
                   "existing files are not replaced)"});
  Flags flags(kCommand, specs);
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(
        stdout,
        ("rlshape-sim record [--task " + task_choices() +
         "] [--grid N | --map FILE|NAME | --env-cmd \"PROGRAM ARGS\"] [--episodes E] --out DIR")
            .c_str(),
        "Writes the teacher's demonstrations as NumPy files: frames.npy (uint8, "
        "n x 84 x 84), actions.npy (int32, n) and episode_starts.npy (int32, E: "
        "each episode's first pair, k * the route), n = E * the teacher's route "
        "(2N - 3 on the grid).");
    std::printf("\n%s", builtin_map_help().c_str());
    return 0;
  }
  int64_t episodes = 0;
  TaskChoice choice;
  if (!read_task_choice(flags, &choice) || !flags.integer("episodes", 1, 1000, 5, &episodes)) {
    return 2;
  }
  if (!flags.has("out") || flags.text("out", "").empty()) {
    std::fprintf(stderr, "%s: --out DIR is required\n", kCommand);
    return 2;
  }
  const std::string no_teacher =
      choice.task->no_teacher == nullptr ? "" : choice.task->no_teacher(choice);
  if (!no_teacher.empty()) {
    std::fprintf(stderr,
                 "%s: %s: nothing to record; give train a folder of your own demonstrations, "
                 "--demos FOLDER (frames.npy, actions.npy)\n",
                 kCommand, no_teacher.c_str());
    return 2;
  }
  const std::string out = flags.text("out", "");
  for (const char* name : {kDemoFramesFile, kDemoActionsFile, kDemoEpisodesFile}) {
    if (path_exists(out + "/" + name)) {
      std::fprintf(stderr, "%s: --out %s already holds %s; not replacing it\n", kCommand,
                   out.c_str(), name);
      return 2;
    }
  }
  // The task with its teacher's memory, from a region of exactly its plan (host, before any
  // file is written).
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
  const int64_t pairs = episodes * task->route_length();
  if (pairs > kMaxDemoPairs) {
    std::fprintf(stderr, "%s: --episodes %lld gives %s pairs, more than the %s a run holds\n",
                 kCommand, static_cast<long long>(episodes),
                 grouped(static_cast<uint64_t>(pairs)).text, grouped(kMaxDemoPairs).text);
    return 2;
  }
  std::vector<uint8_t> frames(static_cast<size_t>(pairs) * kFrameBytes);
  std::vector<int32_t> actions(static_cast<size_t>(pairs));
  // Every episode is the teacher's whole route from the start, so episode k begins at pair
  // k * route (the task refuses a count off that grid rather than write wrong boundaries).
  std::vector<uint8_t> starts(static_cast<size_t>(pairs));
  int32_t count = 0;
  status =
      task->collect_demonstrations(static_cast<int32_t>(episodes), frames.data(), actions.data(),
                                   starts.data(), static_cast<int32_t>(pairs), &count);
  std::string error;
  if (status.ok() && !make_directories(out, &error)) {
    std::fprintf(stderr, "%s: --out %s\n", kCommand, error.c_str());
    return 1;
  }
  if (status.ok()) {
    status = write_demo_folder(out.c_str(), frames.data(), actions.data(), count, starts.data());
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }
  std::printf("%s: %d pairs (%lld episodes of %d steps on the %s) in %s/%s, %s and %s\n", kCommand,
              count, static_cast<long long>(episodes), task->route_length(),
              task_description(choice).c_str(), out.c_str(), kDemoFramesFile, kDemoActionsFile,
              kDemoEpisodesFile);
  return 0;
}

}  // namespace rls::tools::sim
