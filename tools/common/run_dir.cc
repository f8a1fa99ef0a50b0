#include "tools/common/run_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "runtime/host/io_faults.h"

namespace rls::tools {
namespace {

constexpr const char* kArgs = "args";
constexpr const char* kCheckpoint = "checkpoint";
constexpr const char* kScores = "scores.csv";
constexpr const char* kSummary = "summary.json";
constexpr const char* kLock = "lock";

}  // namespace

std::string RunDir::args_file() const {
  return path_ + "/" + kArgs;
}
std::string RunDir::checkpoint_file() const {
  return path_ + "/" + kCheckpoint;
}
std::string RunDir::scores_file() const {
  return path_ + "/" + kScores;
}
std::string RunDir::summary_file() const {
  return path_ + "/" + kSummary;
}
std::string RunDir::lock_file() const {
  return path_ + "/" + kLock;
}

bool RunDir::is_pre_checkpoint_file(const std::string& name) {
  return name == kArgs || name == kScores || name == kSummary || name == kLock;
}

int64_t recorded_epochs(const std::string& run_dir) {
  std::ifstream in(RunDir(run_dir).scores_file());
  std::string line;
  int64_t rows = -1;  // the header
  while (std::getline(in, line)) {
    if (!line.empty()) ++rows;
  }
  return std::max<int64_t>(rows, 0);
}

int64_t summarised_epochs(const std::string& run_dir) {
  std::ifstream in(RunDir(run_dir).summary_file());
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
  const std::string path = RunDir(run_dir).lock_file();
  // Through the file layer's fault hook: the lock is a file train creates, so a test that fails
  // each of a run's operations in turn fails this one too.
  const int injected = io_faults::before(io_faults::Op::kOpen, path.c_str());
  fd_ = injected != 0 ? -1 : ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    *error = "cannot create " + path + ": " + std::strerror(injected != 0 ? injected : errno);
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
  const int fd = ::open(RunDir(run_dir).lock_file().c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // releases the shared lock if it was taken
  return locked;
}

}  // namespace rls::tools
