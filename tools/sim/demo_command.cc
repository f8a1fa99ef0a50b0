// rlshape-sim demo: the README's main job. The 5x5 grid, shaping against plain DQN (the fig4
// curves), one seed, a budget that ends in a few minutes on 2 cores; then the CSV, the SVG plot,
// the grid sheet and the trained Q into one directory, and the final scores on the terminal.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "env/grid_nav.h"
#include "runtime/weight_file.h"
#include "tools/export/grid_calibration.h"
#include "tools/export/rlsw_writer.h"
#include "tools/export/run_loader.h"
#include "tools/sim/commands.h"
#include "tools/sim/flags.h"
#include "tools/sim/grid_sheet.h"
#include "tools/sim/image_io.h"

namespace rls::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim demo";

// The value of a top-level number field in a summary.json written by train.
std::string json_field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  const std::string tag = "\"" + key + "\": ";
  const size_t at = json.find(tag);
  if (at == std::string::npos) return "?";
  const size_t start = at + tag.size();
  return json.substr(start, json.find_first_of(",\n", start) - start);
}

bool copy_file(const std::string& from, const std::string& to) {
  std::ifstream in(from, std::ios::binary);
  if (!in) return false;
  std::stringstream bytes;
  bytes << in.rdbuf();
  const std::string body = bytes.str();
  return write_file_atomically(to, std::vector<uint8_t>(body.begin(), body.end())).ok();
}

}  // namespace

int demo_main(int argc, char** argv) {
  Flags flags(kCommand, {
                            {"out", "DIR", "where everything goes (default ./rlshape-demo)"},
                            {"epochs", "E", "epochs per run (default 10)"},
                            {"steps-per-epoch", "S", "training steps per epoch (default 1000)"},
                            {"jobs", "J", "runs at a time (default 2: the two runs in parallel)"},
                        });
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, "rlshape-sim demo [--out DIR] [--epochs E] [--steps-per-epoch S]",
                     "Trains shaped and plain DQN on the 5x5 grid side by side (the paper's Fig. 4 "
                     "at a small budget) and writes the scores, the plot, the grid sheet and the "
                     "trained Q. Finished runs in DIR are reused.");
    return 0;
  }
  int64_t epochs = 0, steps = 0, jobs = 0;
  if (!flags.integer("epochs", 1, 100000, 10, &epochs) ||
      !flags.integer("steps-per-epoch", 100, 1000000, 1000, &steps) ||
      !flags.integer("jobs", 1, 64, 2, &jobs)) {
    return 2;
  }
  const std::string dir = flags.text("out", "rlshape-demo");
  struct stat info;
  if (::stat(dir.c_str(), &info) == 0 && !S_ISDIR(info.st_mode)) {
    std::fprintf(stderr, "%s: --out %s exists and is not a directory\n", kCommand, dir.c_str());
    return 2;
  }
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "%s: --out %s: cannot create the directory: %s\n", kCommand, dir.c_str(),
                 std::strerror(errno));
    return 1;
  }
  const std::string runs = dir + "/runs";
  // The budget: epsilon decays over 4 epochs and learning starts after 200 transitions, so that
  // the 10,000 steps show the difference shaping makes (the paper decays over 100,000 steps).
  std::vector<std::string> args = {"experiment",
                                   "fig4",
                                   "--grid",
                                   "5",
                                   "--seeds",
                                   "1",
                                   "--epochs",
                                   std::to_string(epochs),
                                   "--steps-per-epoch",
                                   std::to_string(steps),
                                   "--eps-decay-steps",
                                   std::to_string(4 * steps),
                                   "--replay-start",
                                   "200",
                                   "--jobs",
                                   std::to_string(jobs),
                                   "--out",
                                   runs};
  std::vector<char*> argv_experiment;
  for (std::string& arg : args)
    argv_experiment.push_back(arg.data());
  std::printf("%s: shaping vs plain DQN on 5x5, %lld epochs of %lld steps, %lld runs at a time\n",
              kCommand, static_cast<long long>(epochs), static_cast<long long>(steps),
              static_cast<long long>(jobs));
  std::fflush(stdout);
  const int code =
      experiment_main(static_cast<int>(argv_experiment.size()), argv_experiment.data());
  if (code != 0) return code;

  if (!copy_file(runs + "/fig4.csv", dir + "/scores.csv") ||
      !copy_file(runs + "/fig4.svg", dir + "/scores.svg")) {
    std::fprintf(stderr, "%s: cannot copy the plot into %s\n", kCommand, dir.c_str());
    return 1;
  }
  GridNav grid;
  std::vector<uint8_t> rgb;
  int side = 0;
  std::vector<uint8_t> png;
  Status status = render_grid_sheet(grid, &rgb, &side);
  if (status.ok()) status = encode_png({rgb.data(), side, side, PixelFormat::kRgb8}, &png);
  if (status.ok()) status = write_file_atomically(dir + "/grid.png", png);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: grid sheet: %s\n", kCommand, status.message());
    return 1;
  }
  // The shaped run's Q as flat binaries a robot controller reads in place: f32, and int8 with
  // calibrated rounding on the grid's states, as rlshape-export makes it by default.
  exporter::LoadedRun trained;
  status = exporter::load_run(runs + "/shaping/seed1", &trained);
  std::vector<uint8_t> f32_bytes, int8_bytes;
  exporter::CalibrationReport report;
  int states = 0;
  if (status.ok()) {
    status = exporter::build_rlsw(trained.q.data(), trained.actions, WeightDtype::kF32, &f32_bytes);
  }
  if (status.ok()) {
    status = exporter::build_rlsw_calibrated_on_grid(
        trained.q.data(), trained.actions, trained.grid, 0, &int8_bytes, &report, &states);
  }
  if (status.ok()) status = write_file_atomically(dir + "/q-shaping-f32.rlsw", f32_bytes);
  if (status.ok()) status = write_file_atomically(dir + "/q-shaping-int8.rlsw", int8_bytes);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: exporting the trained Q: %s\n", kCommand, status.message());
    return 1;
  }

  std::printf("\nfinal scores after %lld epochs (successful greedy test sessions):\n",
              static_cast<long long>(epochs));
  for (const char* curve : {"shaping", "plain"}) {
    const std::string summary = runs + "/" + curve + "/seed1/summary.json";
    std::printf("  %-8s score %s, first success at epoch %s, %s target updates, %s s\n", curve,
                json_field(summary, "final_score").c_str(),
                json_field(summary, "first_success_epoch").c_str(),
                json_field(summary, "target_updates").c_str(),
                json_field(summary, "wall_seconds").c_str());
  }
  std::printf("\n  %s/scores.csv    score per epoch and curve\n", dir.c_str());
  std::printf("  %s/scores.svg    the plot (open it in a browser)\n", dir.c_str());
  std::printf("  %s/grid.png      the 5x5 grid as the agent sees it (start green, goal red)\n",
              dir.c_str());
  std::printf(
      "  %s/q-shaping-f32.rlsw, q-shaping-int8.rlsw  the shaped run's Q for a controller\n"
      "      (try: rlshape-sim eval --weights %s/q-shaping-int8.rlsw --grid 5 \\\n"
      "            --reference %s/q-shaping-f32.rlsw)\n",
      dir.c_str(), dir.c_str(), dir.c_str());
  std::printf(
      "      int8 calibrated on the grid's %d states: max |Q_int8 - Q_f32| %.5f there "
      "(nearest rounding %.5f)\n",
      states, report.max_q_error_calibrated, report.max_q_error_plain);
  std::printf("  %s/runs/         both runs: scores.csv, summary.json, checkpoint\n", dir.c_str());
  return 0;
}

}  // namespace rls::sim
