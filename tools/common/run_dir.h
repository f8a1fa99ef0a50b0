// A training run's directory as other commands see it: its state (finished, running, resumable),
// the lock a train process holds on it, the identity of its configuration, and the search for an
// identical run elsewhere (so an experiment reuses it instead of training it again).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/common/run_options.h"

namespace rls::sim {

bool path_exists(const std::string& path);
// `path` made absolute against the working directory (no symlinks resolved), "." and ".."
// components and doubled slashes removed.
std::string absolute_path(const std::string& path);
// mkdir -p; false with the reason in *error.
bool make_directories(const std::string& path, std::string* error);

// The whole-epoch rows in DIR/scores.csv (a running run's progress), 0 if there is none.
int64_t recorded_epochs(const std::string& run_dir);
// epochs_completed from DIR/summary.json (written when a run ends or stops), -1 if there is none.
int64_t summarised_epochs(const std::string& run_dir);

// The exclusive lock a train process holds on DIR/lock while it runs.
class RunLock {
 public:
  RunLock() = default;
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  // False with a one-line reason if another process holds it or the file cannot be made.
  bool acquire(const std::string& run_dir, std::string* error);

 private:
  int fd_ = -1;
};
// Whether some process holds DIR's lock now.
bool run_is_locked(const std::string& run_dir);

// A configuration's identity: every option that can change a run's scores, as canonical text,
// with defaults filled in (so `--eps-start 1.0` and no flag are the same run). Leaves out what
// cannot (threads, the output options) and the epoch count (a longer run's first epochs are the
// shorter one's).
std::string run_identity(const RunOptions& options);
// The identity of the run saved in DIR/args; false if it has none or the file does not parse.
bool read_run_identity(const std::string& run_dir, std::string* identity);

// Runs of other experiments under ROOT (ROOT/<experiment>/<curve>/seed*, a directory that is not
// a symlink, in an experiment directory, i.e. one holding experiment.txt) with this identity;
// `exclude` (an experiment directory) is skipped. The one with the most recorded epochs first.
std::vector<std::string> find_identical_runs(const std::string& root, const std::string& exclude,
                                             const std::string& identity);

}  // namespace rls::sim
