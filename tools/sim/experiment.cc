#include "tools/sim/experiment.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/common/run_dir.h"

namespace rls::tools::sim {

std::vector<CurveSpec> figure_curves(const std::string& figure) {
  if (figure == "fig3") {
    std::vector<CurveSpec> curves = {
        {"adaptive", "adaptive", {"--shaping", "off", "--target-update", "adaptive"}}};
    for (const char* k : {"10000", "2500", "500", "100"}) {
      curves.push_back({std::string("static-") + k,
                        std::string("static K=") + k,
                        {"--shaping", "off", "--target-update", k}});
    }
    return curves;
  }
  if (figure == "fig4" || figure == "fig5" || figure == "fig6") {
    const std::string update = figure == "fig5" ? "500" : "adaptive";
    const std::string eps = figure == "fig6" ? "0.4" : "1.0";
    return {
        {"shaping",
         "shaping (DQN + P)",
         {"--shaping", "on", "--target-update", update, "--eps-start", eps}},
        {"plain", "plain DQN", {"--shaping", "off", "--target-update", update, "--eps-start", eps}},
    };
  }
  // Fig. 4's comparison for the actor-critic, and both algorithms side by side. The algorithms
  // figure's curves carry exactly the flags of fig4's and a2c's, so beside those experiments in a
  // work folder its every run is reused, not retrained.
  const CurveSpec a2c_shaping = {"shaping", "A2C + P", {"--algo", "a2c", "--shaping", "on"}};
  const CurveSpec a2c_plain = {"plain", "plain A2C", {"--algo", "a2c", "--shaping", "off"}};
  if (figure == "a2c") return {a2c_shaping, a2c_plain};
  if (figure == "algorithms") {
    std::vector<CurveSpec> curves = figure_curves("fig4");
    curves[0].name = "dqn-shaping";
    curves[1].name = "dqn-plain";
    curves.push_back({"a2c-shaping", a2c_shaping.label, a2c_shaping.flags});
    curves.push_back({"a2c-plain", a2c_plain.label, a2c_plain.flags});
    return curves;
  }
  // Asynchrony against lock-step, both shaped: its A2C curve is a2c's shaping curve.
  if (figure == "a3c") {
    return {{"a3c-shaping", "A3C + P", {"--algo", "a3c", "--shaping", "on"}},
            {"a2c-shaping", a2c_shaping.label, a2c_shaping.flags}};
  }
  return {};
}

std::string figure_title(const std::string& figure) {
  if (figure == "fig3") return "Fig. 3: adaptive vs static target updates (no shaping)";
  if (figure == "fig4") return "Fig. 4: shaping vs plain DQN, adaptive target updates";
  if (figure == "fig5") return "Fig. 5: shaping vs plain DQN, static K=500";
  if (figure == "fig6") return "Fig. 6: shaping vs plain DQN, adaptive, initial epsilon 0.4";
  if (figure == "a2c") return "A2C: shaping vs plain A2C";
  if (figure == "algorithms") return "DQN and A2C, each with and without shaping";
  if (figure == "a3c") return "A3C against A2C, both with shaping";
  return figure;
}

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream row(line);
  std::string field;
  while (std::getline(row, field, ','))
    fields.push_back(field);
  return fields;
}

// The "score" column by its name in the header: DQN's scores.csv has it third, A2C's fourth
// (after the sampled test's success).
std::vector<int> read_scores(const std::string& path) {
  std::vector<int> scores;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return scores;
  const std::vector<std::string> header = split_csv(line);
  const size_t column = std::find(header.begin(), header.end(), "score") - header.begin();
  if (column == header.size()) return scores;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split_csv(line);
    if (fields.size() <= column) break;
    scores.push_back(std::atoi(fields[column].c_str()));
  }
  return scores;
}

}  // namespace

std::string curve_run_dir(const std::string& dir, const std::string& curve, int64_t seed) {
  return dir + "/" + curve + "/seed" + std::to_string(seed);
}

std::string manifest_file(const std::string& dir) {
  return dir + "/experiment.txt";
}

CurveSummary summarise_curve(const std::string& dir, const CurveSpec& curve, int64_t seeds,
                             int64_t max_epochs) {
  CurveSummary summary;
  summary.name = curve.name;
  summary.label = curve.label;
  std::vector<std::vector<int>> runs;
  for (int64_t seed = 1; seed <= seeds; ++seed) {
    std::vector<int> scores =
        read_scores(RunDir(curve_run_dir(dir, curve.name, seed)).scores_file());
    if (max_epochs > 0 && static_cast<int64_t>(scores.size()) > max_epochs) {
      scores.resize(static_cast<size_t>(max_epochs));
    }
    if (!scores.empty()) runs.push_back(std::move(scores));
  }
  summary.runs = static_cast<int>(runs.size());
  if (runs.empty()) return summary;
  size_t epochs = runs[0].size();
  for (const auto& run : runs)
    epochs = std::min(epochs, run.size());
  for (size_t e = 0; e < epochs; ++e) {
    double sum = 0;
    int low = runs[0][e];
    int high = runs[0][e];
    for (const auto& run : runs) {
      sum += run[e];
      low = std::min(low, run[e]);
      high = std::max(high, run[e]);
    }
    summary.epochs.push_back(static_cast<int>(e + 1));
    summary.mean.push_back(sum / static_cast<double>(runs.size()));
    summary.min.push_back(low);
    summary.max.push_back(high);
  }
  return summary;
}

std::string manifest_text(const ExperimentManifest& m) {
  std::ostringstream text;
  text << "figure=" << m.figure << "\n";
  if (m.task == "grid") {
    text << "grid=" << m.grid << "\n";
  } else {
    text << "task=" << m.task << "\nmap=" << m.map << "\nmap_crc32=" << m.map_crc32 << "\n";
  }
  text << "seeds=" << m.seeds << "\nepochs=" << m.epochs
       << "\nsteps_per_epoch=" << m.steps_per_epoch << "\n";
  if (!m.flags.empty()) text << "flags=" << m.flags << "\n";
  return text.str();
}

std::string manifest_task_text(const ExperimentManifest& m) {
  if (m.task == "grid") return std::to_string(m.grid) + "x" + std::to_string(m.grid) + " grid";
  // A built-in map's name, or the file's name without its folder.
  const size_t slash = m.map.find_last_of('/');
  return m.task + " " + (slash == std::string::npos ? m.map : m.map.substr(slash + 1));
}

bool read_manifest(const std::string& dir, ExperimentManifest* manifest, std::string* error) {
  const std::string path = manifest_file(dir);
  std::ifstream in(path);
  if (!in) {
    *error = path + " is missing (not an experiment directory)";
    return false;
  }
  std::map<std::string, std::string> values;
  std::string line;
  while (std::getline(in, line)) {
    const size_t equals = line.find('=');
    if (equals != std::string::npos) values[line.substr(0, equals)] = line.substr(equals + 1);
  }
  manifest->figure = values["figure"];
  if (figure_curves(manifest->figure).empty()) {
    *error = "unknown figure '" + manifest->figure + "' in " + path;
    return false;
  }
  manifest->task = values.count("task") != 0 ? values["task"] : "grid";
  manifest->map = values["map"];
  manifest->map_crc32 = values["map_crc32"];
  manifest->flags = values["flags"];
  manifest->grid = 0;
  if (manifest->task != "grid" && (manifest->map.empty() || manifest->map_crc32.empty())) {
    *error = path + ": task " + manifest->task + " without its map and map_crc32";
    return false;
  }
  std::vector<std::pair<const char*, int64_t*>> fields = {
      {"seeds", &manifest->seeds},
      {"epochs", &manifest->epochs},
      {"steps_per_epoch", &manifest->steps_per_epoch}};
  if (manifest->task == "grid") fields.insert(fields.begin(), {"grid", &manifest->grid});
  for (auto [key, field] : fields) {
    const std::string& text = values[key];
    char* end = nullptr;
    const long long value = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || value < 1) {
      *error = path + ": " + key + " is missing or not a positive integer";
      return false;
    }
    *field = value;
  }
  return true;
}

}  // namespace rls::tools::sim
