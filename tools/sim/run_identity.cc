#include "tools/sim/run_identity.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <utility>

#include "runtime/host/demo_folder.h"
#include "tools/common/files.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_loader.h"
#include "tools/sim/experiment.h"

namespace rls::tools::sim {
namespace {

bool is_real_directory(const std::string& path) {
  struct stat info;
  return ::lstat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

std::string real_text(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

}  // namespace

std::string run_identity(const RunOptions& o) {
  const models::AgentConfig& a = o.agent;
  std::ostringstream id;
  id << "grid=" << o.task.grid.size;
  // The tasks beyond the grid by the map's content, not where it is; the grid's identity is as it
  // was, so runs made before tasks existed are still found.
  id << o.task.task->identity(o.task);
  id << " shaping=" << (a.shaping ? "on" : "off") << " target=" << target_update_text(a)
     << " threshold=" << real_text(a.adaptive_threshold) << " eps=" << real_text(a.epsilon_start)
     << ',' << real_text(a.epsilon_end) << ',' << a.epsilon_decay_steps
     << " steps=" << o.protocol.steps_per_epoch << " test=" << o.protocol.test_steps
     << " seed=" << a.seed << " replay=" << a.replay.capacity << " start=" << a.replay_start
     << " every=" << a.train_every << " batch=" << a.batch << " gamma=" << real_text(a.gamma)
     << " optimizer=" << (a.q_optimizer.kind == models::OptimizerKind::kAdam ? "adam" : "rmsprop")
     << " lr=" << real_text(a.q_optimizer.learning_rate)
     << " init_q_from_p=" << (a.init_q_from_p ? "on" : "off") << " demos=";
  // Recorded demonstrations by content (pairs and CRCs), not by where the folder is.
  if (o.demos.empty()) {
    id << o.demo_episodes;
  } else {
    id << "npy:" << o.demo_pairs << ':' << o.demo_frames_crc32 << ',' << o.demo_actions_crc32;
  }
  id << " p_epochs=" << a.potential.epochs;
  // Only a history above one frame is named, so one-frame runs made before it existed are found.
  if (a.history > 1) id << " history=" << a.history;
  // Only A2C runs name their algorithm, so DQN runs made before it existed are found.
  if (is_actor_critic(o.algo)) {
    const models::A2cConfig& c = o.a2c;
    id << " algo=" << algo_name(o.algo) << " actors=" << c.actors << " rollout=" << c.rollout
       << " value_coef=" << real_text(c.loss.value_coef)
       << " entropy_coef=" << real_text(c.loss.entropy_coef)
       << " advantage_norm=" << (c.loss.normalise_advantage ? "on" : "off")
       << " clip=" << real_text(c.max_grad_norm)
       << " a2c_lr=" << real_text(c.optimizer.learning_rate);
  }
  return id.str();
}

bool read_run_identity(const std::string& run_dir, std::string* identity) {
  // Another run's file: its errors are not this command's.
  RunOptions options;
  if (!tools::read_saved_options(run_dir, "", nullptr, &options, nullptr).ok()) return false;
  *identity = run_identity(options);
  return true;
}

std::vector<std::string> find_identical_runs(const std::string& root, const std::string& exclude,
                                             const std::string& identity) {
  std::vector<std::pair<int64_t, std::string>> found;
  const std::string skip = absolute_path(exclude);
  for (const std::string& experiment : directory_entries(root)) {
    const std::string experiment_dir = root + "/" + experiment;
    if (absolute_path(experiment_dir) == skip || !is_real_directory(experiment_dir) ||
        !path_exists(manifest_file(experiment_dir))) {
      continue;
    }
    for (const std::string& curve : directory_entries(experiment_dir)) {
      const std::string curve_dir = experiment_dir + "/" + curve;
      if (!is_real_directory(curve_dir)) continue;
      for (const std::string& seed : directory_entries(curve_dir)) {
        const std::string run_dir = curve_dir + "/" + seed;
        std::string other;
        // curve_run_dir's names: seed<k>.
        if (seed.rfind("seed", 0) != 0 || !is_real_directory(run_dir) ||
            !read_run_identity(run_dir, &other) || other != identity) {
          continue;
        }
        found.emplace_back(recorded_epochs(run_dir), run_dir);
      }
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> runs;
  for (const auto& entry : found)
    runs.push_back(entry.second);
  return runs;
}

}  // namespace rls::tools::sim
