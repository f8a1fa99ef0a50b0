// A training run's directory (rlshape-sim train --out DIR) as every tool sees it: the names of the
// files in it (spelled only here), its progress (epochs recorded, epochs summarised) and the lock
// a train process holds on it.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

namespace rls::tools {

class RunDir {
 public:
  explicit RunDir(std::string path) : path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  // The run's flags, one "name=value" a line: what --resume and every reader of the run parse.
  std::string args_file() const;
  // The whole training state after the last finished (or interrupted) epoch.
  std::string checkpoint_file() const;
  // One row per finished epoch, appended as the run goes.
  std::string scores_file() const;
  // The configuration, outcome and resource counts, written when the run ends or stops.
  std::string summary_file() const;
  // flock(2)ed by the train process for as long as it runs.
  std::string lock_file() const;

  // Whether `name` is one of the files a run may have written before its first checkpoint (args,
  // scores, summary, lock): a directory holding only those holds nothing to resume.
  static bool is_pre_checkpoint_file(const std::string& name);

 private:
  std::string path_;
};

// The whole-epoch rows in DIR's scores file (a running run's progress), 0 if there is none.
int64_t recorded_epochs(const std::string& run_dir);
// epochs_completed from DIR's summary (written when a run ends or stops), -1 if there is none.
int64_t summarised_epochs(const std::string& run_dir);

// The exclusive lock a train process holds on DIR's lock file while it runs.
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

}  // namespace rls::tools
