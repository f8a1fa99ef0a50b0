// rlshape-sim experiment: every curve of one of the paper's figures for K seeds, each run a
// separate `rlshape-sim train` process, J at a time; then a per-epoch CSV (mean, min, max of the
// score over seeds) and an SVG plot. Finished runs are not run again, stopped ones resume.
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tools/sim/commands.h"
#include "tools/sim/experiment.h"
#include "tools/sim/flags.h"
#include "tools/sim/run_options.h"
#include "tools/sim/svg_plot.h"

extern char** environ;

namespace rls::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim experiment";
constexpr const char* kUsage =
    "rlshape-sim experiment fig3|fig4|fig5|fig6 --grid N [--seeds K] [--epochs E] "
    "[--steps-per-epoch S] [--jobs J] [--emit-commands] [train flags...] --out DIR\n"
    "       rlshape-sim experiment collect DIR";

// Flags every curve sets itself, so they may not be passed through.
const char* const kCurveFlags[] = {"shaping", "target-update",   "eps-start", "grid",
                                   "epochs",  "steps-per-epoch", "seed"};

bool is_curve_flag(const std::string& name) {
  for (const char* flag : kCurveFlags) {
    if (name == flag) return true;
  }
  return false;
}

std::string self_path() {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return "rlshape-sim";
  path[n] = '\0';
  return path;
}

std::string shell_quote(const std::string& text) {
  if (!text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789-_./=:,+") == std::string::npos) {
    return text;
  }
  std::string out = "'";
  for (char c : text)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool file_exists(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0;
}

std::map<std::string, std::string> read_key_values(const std::string& path) {
  std::map<std::string, std::string> values;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const size_t equals = line.find('=');
    if (equals != std::string::npos) values[line.substr(0, equals)] = line.substr(equals + 1);
  }
  return values;
}

// A finished run has a summary saying it completed the epochs asked for.
bool run_finished(const std::string& run_dir, int64_t epochs) {
  std::ifstream in(run_dir + "/summary.json");
  if (!in) return false;
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  return json.find("\"epochs_completed\": " + std::to_string(epochs) + ",") != std::string::npos &&
         json.find("\"interrupted\": false") != std::string::npos;
}

struct Run {
  std::string curve;
  int seed;
  std::string dir;
  std::vector<std::string> argv;
};

pid_t spawn(const Run& run, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& arg : run.argv)
    argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
}

int collect(const std::string& dir) {
  const auto meta = read_key_values(dir + "/experiment.txt");
  if (meta.count("figure") == 0) {
    std::fprintf(stderr, "%s collect: %s/experiment.txt is missing (not an experiment directory)\n",
                 kCommand, dir.c_str());
    return 2;
  }
  const std::string figure = meta.at("figure");
  const std::vector<CurveSpec> curves = figure_curves(figure);
  if (curves.empty()) {
    std::fprintf(stderr, "%s collect: unknown figure '%s' in %s/experiment.txt\n", kCommand,
                 figure.c_str(), dir.c_str());
    return 2;
  }
  std::ostringstream csv;
  csv << "epoch,curve,runs,mean,min,max\n";
  std::vector<PlotSeries> series;
  int curves_with_data = 0;
  for (const CurveSpec& curve : curves) {
    const CurveSummary summary = summarise_curve(dir, curve);
    PlotSeries s;
    s.label = curve.label + " (" + std::to_string(summary.runs) + ")";
    for (size_t e = 0; e < summary.epochs.size(); ++e) {
      csv << summary.epochs[e] << ',' << curve.name << ',' << summary.runs << ',' << summary.mean[e]
          << ',' << summary.min[e] << ',' << summary.max[e] << '\n';
      s.x.push_back(summary.epochs[e]);
      s.mean.push_back(summary.mean[e]);
      s.low.push_back(summary.min[e]);
      s.high.push_back(summary.max[e]);
    }
    curves_with_data += summary.epochs.empty() ? 0 : 1;
    series.push_back(std::move(s));
  }
  const std::string grid = meta.count("grid") ? meta.at("grid") : "?";
  const std::string steps = meta.count("steps_per_epoch") ? meta.at("steps_per_epoch") : "?";
  PlotText text;
  text.title =
      figure_title(figure) + " - " + grid + "x" + grid + " grid, " + steps + " steps per epoch";
  text.x_label = "epoch";
  text.y_label = "score (successful test sessions so far)";
  const std::string csv_path = dir + "/" + figure + ".csv";
  const std::string svg_path = dir + "/" + figure + ".svg";
  for (const auto& [path, body] : {std::make_pair(csv_path, csv.str()),
                                   std::make_pair(svg_path, render_svg_plot(text, series))}) {
    std::ofstream out(path + ".tmp");
    out << body;
    out.close();
    if (!out || std::rename((path + ".tmp").c_str(), path.c_str()) != 0) {
      std::fprintf(stderr, "%s collect: cannot write %s\n", kCommand, path.c_str());
      return 1;
    }
  }
  std::printf("%s: %d of %zu curves have data; wrote %s and %s\n", figure.c_str(), curves_with_data,
              curves.size(), csv_path.c_str(), svg_path.c_str());
  return 0;
}

}  // namespace

int experiment_main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "collect") == 0) {
    if (argc != 3) {
      std::fprintf(stderr, "usage: rlshape-sim experiment collect DIR\n");
      return 2;
    }
    return collect(argv[2]);
  }
  std::vector<FlagSpec> specs = {
      {"grid", "N", "grid size (2..1000; default 5)"},
      {"seeds", "K", "seeds per curve (1..1000; default 3)"},
      {"epochs", "E", "epochs per run (default 1000, the paper's)"},
      {"steps-per-epoch", "S", "training steps per epoch (default 2500)"},
      {"jobs", "J", "runs at a time (default: the number of cores)"},
      {"out", "DIR", "experiment directory (required)"},
      {"emit-commands", nullptr, "print the runs' command lines and run nothing"},
  };
  for (const FlagSpec& spec : run_flag_specs(false)) {
    if (!is_curve_flag(spec.name)) specs.push_back(spec);
  }
  if (argc < 2 || argv[1][0] == '-') {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
      Flags(kCommand, specs)
          .print_help(stdout, kUsage, "Runs every curve of one of the paper's figures.");
      return 0;
    }
    std::fprintf(stderr, "%s: name a figure (fig3, fig4, fig5, fig6) or collect\nusage: %s\n",
                 kCommand, kUsage);
    return 2;
  }
  const std::string figure = argv[1];
  const std::vector<CurveSpec> curves = figure_curves(figure);
  if (curves.empty()) {
    std::fprintf(stderr, "%s: unknown figure '%s' (fig3, fig4, fig5, fig6 or collect)\n", kCommand,
                 figure.c_str());
    return 2;
  }
  Flags flags(kCommand, specs);
  if (!flags.parse(argc - 1, argv + 1)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage, "Runs every curve of one of the paper's figures.");
    return 0;
  }
  int64_t grid = 0, seeds = 0, epochs = 0, steps = 0, jobs = 0;
  const int64_t cores = std::max(1u, std::thread::hardware_concurrency());
  if (!flags.integer("grid", 2, 1000, 5, &grid) || !flags.integer("seeds", 1, 1000, 3, &seeds) ||
      !flags.integer("epochs", 1, 10000000, 1000, &epochs) ||
      !flags.integer("steps-per-epoch", 1, 100000000, 2500, &steps) ||
      !flags.integer("jobs", 1, 256, cores, &jobs)) {
    return 2;
  }
  if (!flags.has("out")) {
    std::fprintf(stderr, "%s: --out DIR is required\n", kCommand);
    return 2;
  }
  const std::string dir = flags.text("out", "");
  // Pass-through flags, checked now by the same parser train uses, so a typo fails here once
  // instead of in every run.
  std::vector<std::string> pass_through;
  for (const auto& [name, value] : flags.given()) {
    bool own = false;
    for (const char* flag :
         {"grid", "seeds", "epochs", "steps-per-epoch", "jobs", "out", "emit-commands"}) {
      own |= name == flag;
    }
    if (own) continue;
    pass_through.push_back("--" + name);
    pass_through.push_back(value);
  }
  {
    std::vector<std::string> check_args = {"train"};
    check_args.insert(check_args.end(), pass_through.begin(), pass_through.end());
    std::vector<char*> check_argv;
    for (std::string& arg : check_args)
      check_argv.push_back(arg.data());
    Flags check("rlshape-sim experiment", run_flag_specs(false));
    RunOptions ignored;
    if (!check.parse(static_cast<int>(check_argv.size()), check_argv.data()) ||
        !read_run_options(check, &ignored)) {
      return 2;
    }
  }

  const std::string exe = self_path();
  std::vector<Run> runs;
  for (const CurveSpec& curve : curves) {
    for (int seed = 1; seed <= seeds; ++seed) {
      Run run;
      run.curve = curve.name;
      run.seed = seed;
      run.dir = dir + "/" + curve.name + "/seed" + std::to_string(seed);
      run.argv = {exe,
                  "train",
                  "--grid",
                  std::to_string(grid),
                  "--epochs",
                  std::to_string(epochs),
                  "--steps-per-epoch",
                  std::to_string(steps),
                  "--seed",
                  std::to_string(seed)};
      run.argv.insert(run.argv.end(), curve.flags.begin(), curve.flags.end());
      run.argv.insert(run.argv.end(), pass_through.begin(), pass_through.end());
      run.argv.insert(run.argv.end(), {"--quiet", "--out", run.dir});
      runs.push_back(std::move(run));
    }
  }
  if (flags.has("emit-commands")) {
    for (const Run& run : runs) {
      std::string line;
      for (const std::string& arg : run.argv)
        line += (line.empty() ? "" : " ") + shell_quote(arg);
      std::printf("%s\n", line.c_str());
    }
    return 0;
  }

  // The experiment's identity; a directory made for another figure or grid is refused.
  const std::string meta_path = dir + "/experiment.txt";
  std::ostringstream meta;
  meta << "figure=" << figure << "\ngrid=" << grid << "\nseeds=" << seeds << "\nepochs=" << epochs
       << "\nsteps_per_epoch=" << steps << "\n";
  if (file_exists(meta_path)) {
    const auto old = read_key_values(meta_path);
    if (old.count("figure") &&
        (old.at("figure") != figure || old.at("grid") != std::to_string(grid) ||
         old.at("steps_per_epoch") != std::to_string(steps))) {
      std::fprintf(stderr,
                   "%s: --out %s holds %s on a %sx%s grid with %s steps per epoch; use another "
                   "directory\n",
                   kCommand, dir.c_str(), old.at("figure").c_str(), old.at("grid").c_str(),
                   old.at("grid").c_str(), old.at("steps_per_epoch").c_str());
      return 2;
    }
  }
  if (!file_exists(dir) && ::mkdir(dir.c_str(), 0755) != 0) {
    std::fprintf(stderr, "%s: --out %s: cannot create: %s\n", kCommand, dir.c_str(),
                 std::strerror(errno));
    return 1;
  }
  {
    std::ofstream out(meta_path);
    out << meta.str();
  }
  for (const CurveSpec& curve : curves)
    ::mkdir((dir + "/" + curve.name).c_str(), 0755);

  std::vector<Run*> pending;
  int skipped = 0;
  for (Run& run : runs) {
    if (run_finished(run.dir, epochs)) {
      ++skipped;
      continue;
    }
    if (file_exists(run.dir + "/checkpoint")) {
      run.argv.insert(run.argv.end() - 2, "--resume");
    } else if (file_exists(run.dir)) {
      // Started but stopped before its first checkpoint: nothing in it is worth keeping.
      for (const char* name : {"args", "scores.csv", "summary.json"}) {
        ::unlink((run.dir + "/" + name).c_str());
      }
      ::rmdir(run.dir.c_str());
    }
    pending.push_back(&run);
  }
  std::printf("%s on %lldx%lld: %zu runs (%d already finished), %lld at a time, in %s\n",
              figure.c_str(), static_cast<long long>(grid), static_cast<long long>(grid),
              runs.size(), skipped, static_cast<long long>(jobs), dir.c_str());
  std::fflush(stdout);

  std::map<pid_t, Run*> running;
  size_t next = 0;
  int finished = 0, failed = 0;
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int64_t>(running.size()) < jobs) {
      Run* run = pending[next++];
      const pid_t pid = spawn(*run, run->dir + ".log");
      if (pid < 0) {
        std::fprintf(stderr, "%s: cannot start %s\n", kCommand, run->argv[0].c_str());
        ++failed;
        continue;
      }
      running[pid] = run;
    }
    int wait_status = 0;
    const pid_t pid = ::wait(&wait_status);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    Run* run = it->second;
    running.erase(it);
    ++finished;
    const bool ok = WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
    failed += ok ? 0 : 1;
    std::printf("[%d/%zu] %s seed %d %s (log %s.log)\n", finished, pending.size(),
                run->curve.c_str(), run->seed, ok ? "done" : "FAILED", run->dir.c_str());
    std::fflush(stdout);
  }
  const int collected = collect(dir);
  if (failed > 0) {
    std::fprintf(stderr, "%s: %d run(s) failed; see their logs\n", kCommand, failed);
    return 1;
  }
  return collected;
}

}  // namespace rls::sim
