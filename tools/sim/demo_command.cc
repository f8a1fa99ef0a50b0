// rlshape-sim demo: the README's main job. The 5x5 grid, shaping against plain DQN (the fig4
// curves), 3 seeds per curve through `experiment` (its seeds, resumption, CSV and min-max band
// plot), a budget that ends in a few minutes on 2 cores (README.md); then the CSV, the SVG plot,
// the grid sheet and the shaped seed-1 Q into one directory, and the per-curve table on the
// terminal.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "env/grid_nav.h"
#include "models/export/rlsw_writer.h"
#include "runtime/weight_file.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/common/grid_sheet.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_loader.h"
#include "tools/common/task_calibration.h"
#include "tools/sim/commands.h"
#include "tools/sim/experiment.h"
#include "tools/sim/image_io.h"

namespace rls::tools::sim {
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

// "3" or "-" for a run that never succeeded.
std::string first_success_text(const std::string& summary_path) {
  const std::string value = json_field(summary_path, "first_success_epoch");
  return value == "null" ? "-" : value;
}

// One row per curve: the final score over the seeds (mean, min-max), each seed's first success,
// and each seed's wall time.
void print_curve_table(const std::string& runs, int64_t seeds, int64_t epochs) {
  std::printf("\n%-20s %5s  %-27s %-22s %s\n", "curve", "seeds", "final score: mean (min-max)",
              "first success, by seed", "seconds, by seed");
  for (const CurveSpec& curve : figure_curves("fig4")) {
    const CurveSummary summary = summarise_curve(runs, curve, seeds, epochs);
    char score[64] = "n.a.";
    if (!summary.epochs.empty()) {
      std::snprintf(score, sizeof(score), "%.1f (%.0f-%.0f) of %d", summary.mean.back(),
                    summary.min.back(), summary.max.back(), summary.epochs.back());
    }
    std::string firsts, seconds;
    for (int64_t seed = 1; seed <= seeds; ++seed) {
      const std::string path = RunDir(curve_run_dir(runs, curve.name, seed)).summary_file();
      firsts += (seed == 1 ? "" : ", ") + first_success_text(path);
      const std::string wall = json_field(path, "wall_seconds");
      seconds += (seed == 1 ? "" : ", ") + wall.substr(0, wall.find('.'));
    }
    std::printf("%-20s %5d  %-27s %-22s %s\n", curve.label.c_str(), summary.runs, score,
                firsts.c_str(), seconds.c_str());
  }
  std::printf(
      "(score: successful greedy test sessions in %lld epochs; the band in the plot is the\n"
      " min-max over the seeds)\n",
      static_cast<long long>(epochs));
}

bool copy_file(const std::string& from, const std::string& to) {
  std::vector<uint8_t> bytes;
  std::string error;
  return read_whole_file(from, &bytes, &error) && write_file_atomically(to, bytes).ok();
}

// What the command line asks for, checked.
struct DemoOptions {
  int64_t epochs = 0, steps = 0, jobs = 0, seeds = 0;
  std::string dir;
  std::string runs() const { return dir + "/runs"; }
};

// The int8 export's calibration, for the closing lines.
struct ExportSummary {
  models::CalibrationReport report;
  int states = 0;
};

// Parse: false with *code the exit code when the command ends here (help or bad usage).
bool parse_demo(int argc, char** argv, DemoOptions* options, int* code) {
  Flags flags(kCommand, {
                            {"out", "DIR", "where everything goes (default ./rlshape-demo)"},
                            {"epochs", "E", "epochs per run (default 15)"},
                            {"seeds", "K", "seeds per curve (default 3; the plot's bands)"},
                            {"steps-per-epoch", "S", "training steps per epoch (default 1000)"},
                            {"jobs", "J", "runs at a time (default 2: one per core)"},
                        });
  *code = 2;
  if (!flags.parse(argc, argv)) return false;
  if (flags.help_requested()) {
    flags.print_help(
        stdout,
        "rlshape-sim demo [--out DIR] [--epochs E] [--seeds K] [--steps-per-epoch S] "
        "[--jobs J]",
        "Trains shaped and plain DQN on the 5x5 grid, K seeds each (the paper's Fig. 4 "
        "at a small budget), and writes the scores, the plot with min-max bands, the "
        "grid sheet and the trained Q. Finished runs in DIR are reused.");
    *code = 0;
    return false;
  }
  if (!flags.integer("epochs", 1, 100000, 15, &options->epochs) ||
      !flags.integer("seeds", 1, 100, 3, &options->seeds) ||
      !flags.integer("steps-per-epoch", 100, 1000000, 1000, &options->steps) ||
      !flags.integer("jobs", 1, 64, 2, &options->jobs)) {
    return false;
  }
  options->dir = flags.text("out", "rlshape-demo");
  return true;
}

// --out as a directory, made if missing. Returns 0 or the exit code after the error.
int make_out_dir(const std::string& dir) {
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
  return 0;
}

// The fig4 experiment on the 5x5 grid in DIR/runs; returns its exit code.
int run_experiment(const DemoOptions& options) {
  // The budget: epsilon decays over 4 epochs and learning starts after 200 transitions, so that
  // 15 epochs of 1,000 steps show the difference shaping makes (the paper decays over 100,000).
  std::vector<std::string> args = {"experiment",
                                   "fig4",
                                   "--grid",
                                   "5",
                                   "--seeds",
                                   std::to_string(options.seeds),
                                   "--epochs",
                                   std::to_string(options.epochs),
                                   "--steps-per-epoch",
                                   std::to_string(options.steps),
                                   "--eps-decay-steps",
                                   std::to_string(4 * options.steps),
                                   "--replay-start",
                                   "200",
                                   "--jobs",
                                   std::to_string(options.jobs),
                                   "--out",
                                   options.runs()};
  std::vector<char*> argv_experiment;
  for (std::string& arg : args)
    argv_experiment.push_back(arg.data());
  std::printf(
      "%s: shaping vs plain DQN on 5x5, %lld seeds each, %lld epochs of %lld steps, %lld runs at "
      "a time\n",
      kCommand, static_cast<long long>(options.seeds), static_cast<long long>(options.epochs),
      static_cast<long long>(options.steps), static_cast<long long>(options.jobs));
  std::fflush(stdout);
  return experiment_main(static_cast<int>(argv_experiment.size()), argv_experiment.data());
}

bool copy_plot(const DemoOptions& options) {
  if (!copy_file(options.runs() + "/fig4.csv", options.dir + "/scores.csv") ||
      !copy_file(options.runs() + "/fig4.svg", options.dir + "/scores.svg")) {
    std::fprintf(stderr, "%s: cannot copy the plot into %s\n", kCommand, options.dir.c_str());
    return false;
  }
  return true;
}

bool write_grid_sheet(const std::string& dir) {
  GridNav grid;
  std::vector<uint8_t> rgb;
  int side = 0;
  std::vector<uint8_t> png;
  Status status = render_grid_sheet(grid, &rgb, &side);
  if (status.ok()) status = encode_png({rgb.data(), side, side, PixelFormat::kRgb8}, &png);
  if (status.ok()) status = write_file_atomically(dir + "/grid.png", png);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: grid sheet: %s\n", kCommand, status.message());
    return false;
  }
  return true;
}

// The shaped run's Q as flat binaries a robot controller reads in place: f32, and int8 with
// calibrated rounding on the grid's states, as rlshape-export makes it by default.
bool export_trained_q(const DemoOptions& options, ExportSummary* summary) {
  tools::LoadedRun trained;
  Status status = tools::load_run(curve_run_dir(options.runs(), "shaping", 1), &trained);
  std::vector<uint8_t> f32_bytes, int8_bytes;
  int total = 0;
  if (status.ok()) {
    status = models::build_rlsw(trained.q.data(), trained.actions, WeightDtype::kF32, &f32_bytes);
  }
  if (status.ok()) {
    status = tools::build_rlsw_calibrated_on_task(trained.q.data(), trained.actions, trained.task,
                                                  0, &int8_bytes, &summary->report,
                                                  &summary->states, &total);
  }
  if (status.ok()) status = write_file_atomically(options.dir + "/q-shaping-f32.rlsw", f32_bytes);
  if (status.ok()) status = write_file_atomically(options.dir + "/q-shaping-int8.rlsw", int8_bytes);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: exporting the trained Q: %s\n", kCommand, status.message());
    return false;
  }
  return true;
}

void print_summary(const DemoOptions& options, const ExportSummary& exported) {
  const char* dir = options.dir.c_str();
  print_curve_table(options.runs(), options.seeds, options.epochs);
  std::printf("\n  %s/scores.csv    score per epoch and curve (mean, min, max over seeds)\n", dir);
  std::printf("  %s/scores.svg    the plot with min-max bands (open it in a browser)\n", dir);
  std::printf("  %s/grid.png      the 5x5 grid as the agent sees it (start green, goal red)\n",
              dir);
  std::printf(
      "  %s/q-shaping-f32.rlsw, q-shaping-int8.rlsw  the shaped seed-1 run's Q for a controller\n"
      "      (try: rlshape-sim eval --weights %s/q-shaping-int8.rlsw --grid 5 \\\n"
      "            --reference %s/q-shaping-f32.rlsw)\n",
      dir, dir, dir);
  std::printf(
      "      int8 calibrated on the grid's %d states: max |Q_int8 - Q_f32| %.5f there "
      "(nearest rounding %.5f)\n",
      exported.states, exported.report.max_q_error_calibrated, exported.report.max_q_error_plain);
  std::printf("  %s/runs/         every run: scores.csv, summary.json, checkpoint\n", dir);
}

}  // namespace

int demo_main(int argc, char** argv) {
  DemoOptions options;
  int code = 0;
  if (!parse_demo(argc, argv, &options, &code)) return code;
  code = make_out_dir(options.dir);
  if (code == 0) code = run_experiment(options);
  if (code != 0) return code;
  ExportSummary exported;
  if (!copy_plot(options) || !write_grid_sheet(options.dir) ||
      !export_trained_q(options, &exported)) {
    return 1;
  }
  print_summary(options, exported);
  return 0;
}

}  // namespace rls::tools::sim
