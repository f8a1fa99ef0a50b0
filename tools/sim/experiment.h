// The paper's experiments (Figs. 3-6): which curves each figure compares, the train runs that make
// them, and the aggregation of their scores.csv files into a per-epoch table and a plot.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rls::tools::sim {

struct CurveSpec {
  std::string name;                // directory name, e.g. "adaptive" or "static-500"
  std::string label;               // legend text
  std::vector<std::string> flags;  // train flags that define it
};

// The curves of fig3..fig6 (the paper's, DQN), a2c (shaping against plain A2C), algorithms
// (fig4's two curves and a2c's) and a3c (A3C + P against A2C + P), or an empty list for an
// unknown figure.
std::vector<CurveSpec> figure_curves(const std::string& figure);
std::string figure_title(const std::string& figure);

struct CurveSummary {
  std::string name;
  std::string label;
  int runs = 0;  // runs (seeds) that contributed
  std::vector<int> epochs;
  std::vector<double> mean, min, max;
};

// An experiment's folder: DIR/<curve>/seed<k> is one of its train runs (a RunDir), DIR's manifest
// says what it was asked for.
std::string curve_run_dir(const std::string& dir, const std::string& curve, int64_t seed);
std::string manifest_file(const std::string& dir);

// Reads the scores of DIR/<curve>/seed1..seeds (runs without one are left out); epochs are kept
// while every run that has data has them, and at most `max_epochs` (0: no limit).
CurveSummary summarise_curve(const std::string& dir, const CurveSpec& curve, int64_t seeds,
                             int64_t max_epochs);

// DIR's manifest (experiment.txt): what `experiment` was asked for, written before any run starts.
struct ExperimentManifest {
  std::string figure;
  int64_t grid = 0;  // the grid task's size; 0 for the tasks with a map
  // The task beyond the grid ("maze", "first-person"; "grid" for the grid), its map as the runs
  // record it and its CRC32 (hex); the map fields are empty for the grid.
  std::string task = "grid";
  std::string map;
  std::string map_crc32;
  int64_t seeds = 0;
  int64_t epochs = 0;
  int64_t steps_per_epoch = 0;
  // The train flags the experiment passed to every run ("--history 4 --wall-tags off"), as
  // given; empty when none. Titles carry them: two experiments on one map differ only there.
  std::string flags;
};
std::string manifest_text(const ExperimentManifest& manifest);
// "a 15x15 grid", or "first-person rooms5": the task, for titles and messages.
std::string manifest_task_text(const ExperimentManifest& manifest);
// False with a one-line reason (missing file, unknown figure, a missing or bad field).
bool read_manifest(const std::string& dir, ExperimentManifest* manifest, std::string* error);

// `experiment collect DIR` and `experiment overview DIR... --out FILE.svg`.
int collect_experiment(const std::string& dir);
int overview_main(int argc, char** argv);

}  // namespace rls::tools::sim
