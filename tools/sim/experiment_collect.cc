// rlshape-sim experiment collect DIR: the per-epoch table (mean, min, max of the score over seeds)
// and the plot of one experiment, from whatever runs have scores so far, with the runs that are
// missing or unfinished named. rlshape-sim experiment overview DIR... --out FILE.svg: one figure's
// experiments on several grids side by side, as the paper lays out each of its Figs. 3-6.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "tools/common/files.h"
#include "tools/common/run_dir.h"
#include "tools/sim/experiment.h"
#include "tools/sim/svg_plot.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim experiment";

// The curves of one experiment as plot series (and CSV rows if `csv` is given).
std::vector<PlotSeries> experiment_series(const std::string& dir, const ExperimentManifest& m,
                                          std::ostringstream* csv, int* curves_with_data) {
  std::vector<PlotSeries> series;
  *curves_with_data = 0;
  for (const CurveSpec& curve : figure_curves(m.figure)) {
    const CurveSummary summary = summarise_curve(dir, curve, m.seeds, m.epochs);
    PlotSeries s;
    s.label = curve.label + " (" + std::to_string(summary.runs) + ")";
    for (size_t e = 0; e < summary.epochs.size(); ++e) {
      if (csv != nullptr) {
        *csv << summary.epochs[e] << ',' << curve.name << ',' << summary.runs << ','
             << summary.mean[e] << ',' << summary.min[e] << ',' << summary.max[e] << '\n';
      }
      s.x.push_back(summary.epochs[e]);
      s.mean.push_back(summary.mean[e]);
      s.low.push_back(summary.min[e]);
      s.high.push_back(summary.max[e]);
    }
    *curves_with_data += summary.epochs.empty() ? 0 : 1;
    series.push_back(std::move(s));
  }
  return series;
}

PlotText experiment_text(const ExperimentManifest& m, bool with_figure) {
  PlotText text;
  const std::string grid =
      manifest_task_text(m) + (m.flags.empty() ? std::string() : " (" + m.flags + ")");
  text.title = with_figure ? figure_title(m.figure) + " - " + grid + ", " +
                                 std::to_string(m.steps_per_epoch) + " steps per epoch"
                           : grid;
  text.x_label = "epoch";
  text.y_label = "score (successful test sessions so far)";
  return text;
}

}  // namespace

int collect_experiment(const std::string& dir) {
  ExperimentManifest m;
  std::string error;
  if (!read_manifest(dir, &m, &error)) {
    std::fprintf(stderr, "%s collect: %s\n", kCommand, error.c_str());
    return 2;
  }
  std::ostringstream csv;
  csv << "epoch,curve,runs,mean,min,max\n";
  int curves_with_data = 0;
  const std::vector<PlotSeries> series = experiment_series(dir, m, &csv, &curves_with_data);
  const std::string csv_path = dir + "/" + m.figure + ".csv";
  const std::string svg_path = dir + "/" + m.figure + ".svg";
  // Through the runtime's atomic writer (an ofstream's failed write left its .tmp behind and said
  // neither which file nor why): the error names the file and the system's reason.
  Status status = write_text_atomically(csv_path, csv.str());
  if (status.ok()) {
    status = write_text_atomically(svg_path, render_svg_plot(experiment_text(m, true), series));
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s collect: %s\n", kCommand, status.message());
    return 1;
  }
  // Which runs the table still lacks, so a sweep run elsewhere (parallel, Slurm) can be checked.
  std::vector<std::string> missing, unfinished;
  int total = 0, finished = 0;
  for (const CurveSpec& curve : figure_curves(m.figure)) {
    for (int64_t seed = 1; seed <= m.seeds; ++seed) {
      ++total;
      const std::string name = curve.name + "/seed" + std::to_string(seed);
      const std::string run_dir = dir + "/" + name;
      const int64_t epochs = recorded_epochs(run_dir);
      if (!path_exists(RunDir(run_dir).scores_file())) {
        missing.push_back(name);
      } else if (epochs < m.epochs) {
        unfinished.push_back(name + " (" + std::to_string(epochs) + " of " +
                             std::to_string(m.epochs) + " epochs" +
                             (run_is_locked(run_dir) ? ", running" : "") + ")");
      } else {
        ++finished;
      }
    }
  }
  // The files are named inside DIR, which the caller gave: the line (kept as collect.txt beside
  // the results) then holds no path of the machine it ran on.
  std::printf("%s: %d of %d runs finished, %d of %zu curves have data; wrote %s.csv and %s.svg\n",
              m.figure.c_str(), finished, total, curves_with_data, figure_curves(m.figure).size(),
              m.figure.c_str(), m.figure.c_str());
  for (const auto& [what, names] :
       {std::make_pair("missing", &missing), std::make_pair("unfinished", &unfinished)}) {
    if (names->empty()) continue;
    std::string list;
    for (const std::string& name : *names)
      list += (list.empty() ? "" : ", ") + name;
    std::printf("  %s: %s\n", what, list.c_str());
  }
  return 0;
}

int overview_main(int argc, char** argv) {
  constexpr const char* kUsage = "usage: rlshape-sim experiment overview DIR... --out FILE.svg";
  std::vector<std::string> dirs;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf(
          "%s\nOne figure's experiments (one per grid) drawn side by side, smallest grid "
          "first.\n",
          kUsage);
      return 0;
    }
    if (arg == "--out" || arg.rfind("--out=", 0) == 0) {
      if (arg == "--out" && i + 1 >= argc) {
        std::fprintf(stderr, "%s overview: --out needs a value (FILE.svg)\n", kCommand);
        return 2;
      }
      out = arg == "--out" ? argv[++i] : arg.substr(6);
      continue;
    }
    if (arg.rfind("--", 0) == 0) {
      std::fprintf(stderr, "%s overview: unknown flag %s (%s)\n", kCommand, arg.c_str(), kUsage);
      return 2;
    }
    dirs.push_back(arg);
  }
  if (dirs.empty() || out.empty()) {
    std::fprintf(stderr, "%s overview: %s\n", kCommand,
                 dirs.empty() ? "name at least one experiment directory" : "--out is required");
    return 2;
  }
  if (out.size() < 4 || out.compare(out.size() - 4, 4, ".svg") != 0) {
    std::fprintf(stderr, "%s overview: --out must end in .svg (got %s)\n", kCommand, out.c_str());
    return 2;
  }
  std::vector<std::pair<ExperimentManifest, std::string>> experiments;
  for (const std::string& dir : dirs) {
    ExperimentManifest m;
    std::string error;
    if (!read_manifest(dir, &m, &error)) {
      std::fprintf(stderr, "%s overview: %s\n", kCommand, error.c_str());
      return 2;
    }
    if (!experiments.empty() && m.figure != experiments[0].first.figure) {
      std::fprintf(stderr, "%s overview: %s holds %s, %s holds %s: one figure at a time\n",
                   kCommand, dirs[0].c_str(), experiments[0].first.figure.c_str(), dir.c_str(),
                   m.figure.c_str());
      return 2;
    }
    experiments.emplace_back(m, dir);
  }
  std::stable_sort(experiments.begin(), experiments.end(),
                   [](const auto& a, const auto& b) { return a.first.grid < b.first.grid; });
  std::vector<PlotPanel> panels;
  std::string steps;
  for (const auto& [m, dir] : experiments) {
    int curves_with_data = 0;
    PlotPanel panel;
    panel.text = experiment_text(m, false);
    panel.series = experiment_series(dir, m, nullptr, &curves_with_data);
    panels.push_back(std::move(panel));
    const std::string these = std::to_string(m.steps_per_epoch);
    steps = steps.empty() || steps == these ? these : "mixed";
  }
  const std::string title = figure_title(experiments[0].first.figure) + " (" + steps +
                            " steps per epoch; line: mean over seeds, band: min to max)";
  const Status status = write_text_atomically(out, render_svg_panels(title, panels));
  if (!status.ok()) {
    std::fprintf(stderr, "%s overview: %s\n", kCommand, status.message());
    return 1;
  }
  std::printf("%s: %zu grid(s) side by side in %s\n", experiments[0].first.figure.c_str(),
              panels.size(), out.c_str());
  return 0;
}

}  // namespace rls::tools::sim
