#include "tools/common/run_dir.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace rls::sim {
namespace {

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* entry = ::readdir(d)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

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

bool path_exists(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0;
}

std::string absolute_path(const std::string& path) {
  std::string full = path;
  if (full.empty() || full[0] != '/') {
    char cwd[4096];
    full =
        (::getcwd(cwd, sizeof(cwd)) != nullptr ? std::string(cwd) : std::string(".")) + "/" + full;
  }
  std::vector<std::string> parts;
  std::istringstream in(full);
  std::string part;
  while (std::getline(in, part, '/')) {
    if (part.empty() || part == ".") continue;
    if (part == "..") {
      if (!parts.empty()) parts.pop_back();
      continue;
    }
    parts.push_back(part);
  }
  std::string out;
  for (const std::string& p : parts)
    out += "/" + p;
  return out.empty() ? "/" : out;
}

bool make_directories(const std::string& path, std::string* error) {
  const std::string full = absolute_path(path);
  size_t at = 0;
  while (at != std::string::npos) {
    at = full.find('/', at + 1);
    const std::string prefix = full.substr(0, at);
    if (prefix.empty() || path_exists(prefix)) continue;
    if (::mkdir(prefix.c_str(), 0755) != 0 && errno != EEXIST) {
      *error = prefix + ": " + std::strerror(errno);
      return false;
    }
  }
  struct stat info;
  if (::stat(full.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)) {
    *error = full + ": not a directory";
    return false;
  }
  return true;
}

int64_t recorded_epochs(const std::string& run_dir) {
  std::ifstream in(run_dir + "/scores.csv");
  std::string line;
  int64_t rows = -1;  // the header
  while (std::getline(in, line)) {
    if (!line.empty()) ++rows;
  }
  return std::max<int64_t>(rows, 0);
}

int64_t summarised_epochs(const std::string& run_dir) {
  std::ifstream in(run_dir + "/summary.json");
  if (!in) return -1;
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  const std::string key = "\"epochs_completed\": ";
  const size_t at = json.find(key);
  if (at == std::string::npos) return -1;
  return std::strtoll(json.c_str() + at + key.size(), nullptr, 10);
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

bool RunLock::acquire(const std::string& run_dir, std::string* error) {
  const std::string path = run_dir + "/lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    *error = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    *error = errno == EWOULDBLOCK
                 ? run_dir + " is being trained by another process (it holds " + path + ")"
                 : "cannot lock " + path + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  return true;
}

bool run_is_locked(const std::string& run_dir) {
  const int fd = ::open((run_dir + "/lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // releases the shared lock if it was taken
  return locked;
}

std::string run_identity(const RunOptions& o) {
  const models::AgentConfig& a = o.agent;
  std::ostringstream id;
  id << "grid=" << o.grid.size << " shaping=" << (a.shaping ? "on" : "off")
     << " target=" << target_update_text(a) << " threshold=" << real_text(a.adaptive_threshold)
     << " eps=" << real_text(a.epsilon_start) << ',' << real_text(a.epsilon_end) << ','
     << a.epsilon_decay_steps << " steps=" << o.protocol.steps_per_epoch
     << " test=" << o.protocol.test_steps << " seed=" << a.seed << " replay=" << a.replay.capacity
     << " start=" << a.replay_start << " every=" << a.train_every << " batch=" << a.batch
     << " gamma=" << real_text(a.gamma)
     << " optimizer=" << (a.q_optimizer.kind == models::OptimizerKind::kAdam ? "adam" : "rmsprop")
     << " lr=" << real_text(a.q_optimizer.learning_rate)
     << " init_q_from_p=" << (a.init_q_from_p ? "on" : "off") << " demos=" << o.demo_episodes
     << " p_epochs=" << a.potential.epochs;
  return id.str();
}

bool read_run_identity(const std::string& run_dir, std::string* identity) {
  std::ifstream in(run_dir + "/args");
  if (!in) return false;
  std::vector<std::string> args = {"train"};
  std::string line;
  while (std::getline(in, line)) {
    if (line.find('=') != std::string::npos) args.push_back("--" + line);
  }
  std::vector<char*> argv;
  for (std::string& arg : args)
    argv.push_back(arg.data());
  Flags flags("", run_flag_specs(true));
  flags.set_error_stream(nullptr);  // another run's file: its errors are not this command's
  RunOptions options;
  const bool ok =
      flags.parse(static_cast<int>(argv.size()), argv.data()) && read_run_options(flags, &options);
  if (!ok) return false;
  *identity = run_identity(options);
  return true;
}

std::vector<std::string> find_identical_runs(const std::string& root, const std::string& exclude,
                                             const std::string& identity) {
  std::vector<std::pair<int64_t, std::string>> found;
  const std::string skip = absolute_path(exclude);
  for (const std::string& experiment : entries(root)) {
    const std::string experiment_dir = root + "/" + experiment;
    if (absolute_path(experiment_dir) == skip || !is_real_directory(experiment_dir) ||
        !path_exists(experiment_dir + "/experiment.txt")) {
      continue;
    }
    for (const std::string& curve : entries(experiment_dir)) {
      const std::string curve_dir = experiment_dir + "/" + curve;
      if (!is_real_directory(curve_dir)) continue;
      for (const std::string& seed : entries(curve_dir)) {
        const std::string run_dir = curve_dir + "/" + seed;
        std::string other;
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

}  // namespace rls::sim
