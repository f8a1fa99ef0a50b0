// rlshape-sim record: the teacher's demonstrations written as a demonstration folder
// (frames.npy, actions.npy), the format `train --demos` reads and np.load opens. Recorded from
// the same episodes train collects itself, so a run from the folder is the teacher's run.
#include <cstdio>
#include <string>
#include <vector>

#include "env/demonstrations.h"
#include "env/grid_nav.h"
#include "runtime/demo_folder.h"
#include "runtime/environment.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/run_dir.h"
#include "tools/sim/commands.h"

namespace rls::sim {

int record_main(int argc, char** argv) {
  constexpr const char* kCommand = "rlshape-sim record";
  Flags flags(kCommand,
              {
                  {"grid", "N", "grid size N (2..1000; default 5)"},
                  {"episodes", "E", "teacher episodes from the start (1..1000; default 5)"},
                  {"out", "DIR",
                   "folder for frames.npy and actions.npy (required; "
                   "existing files are not replaced)"},
              });
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, "rlshape-sim record [--grid N] [--episodes E] --out DIR",
                     "Writes the teacher's demonstrations as NumPy files: frames.npy (uint8, "
                     "n x 84 x 84) and actions.npy (int32, n), n = E * (2N - 3).");
    return 0;
  }
  int64_t grid_size = 0, episodes = 0;
  if (!flags.integer("grid", GridConfig::kMinSize, GridConfig::kMaxSize, 5, &grid_size) ||
      !flags.integer("episodes", 1, 1000, 5, &episodes)) {
    return 2;
  }
  if (!flags.has("out") || flags.text("out", "").empty()) {
    std::fprintf(stderr, "%s: --out DIR is required\n", kCommand);
    return 2;
  }
  const std::string out = flags.text("out", "");
  for (const char* name : {kDemoFramesFile, kDemoActionsFile}) {
    if (path_exists(out + "/" + name)) {
      std::fprintf(stderr, "%s: --out %s already holds %s; not replacing it\n", kCommand,
                   out.c_str(), name);
      return 2;
    }
  }
  GridNav grid;
  Status status = GridNav::create(GridConfig::paper(static_cast<int32_t>(grid_size)), &grid);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: --grid %s\n", kCommand, status.message());
    return 2;
  }
  const int64_t pairs = demonstration_pair_count(grid, static_cast<int32_t>(episodes));
  if (pairs > kMaxDemoPairs) {
    std::fprintf(stderr, "%s: --episodes %lld gives %s pairs, more than the %s a run holds\n",
                 kCommand, static_cast<long long>(episodes),
                 grouped(static_cast<uint64_t>(pairs)).text, grouped(kMaxDemoPairs).text);
    return 2;
  }
  std::vector<uint8_t> frames(static_cast<size_t>(pairs) * kFrameBytes);
  std::vector<int32_t> actions(static_cast<size_t>(pairs));
  int32_t count = 0;
  status = collect_demonstrations(grid, static_cast<int32_t>(episodes), frames.data(),
                                  actions.data(), static_cast<int32_t>(pairs), &count);
  std::string error;
  if (status.ok() && !make_directories(out, &error)) {
    std::fprintf(stderr, "%s: --out %s\n", kCommand, error.c_str());
    return 1;
  }
  if (status.ok()) status = write_demo_folder(out.c_str(), frames.data(), actions.data(), count);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }
  std::printf("%s: %d pairs (%lld episodes of %d steps on the %lldx%lld grid) in %s/%s and %s\n",
              kCommand, count, static_cast<long long>(episodes), grid.shortest_route_length(),
              static_cast<long long>(grid_size), static_cast<long long>(grid_size), out.c_str(),
              kDemoFramesFile, kDemoActionsFile);
  return 0;
}

}  // namespace rls::sim
