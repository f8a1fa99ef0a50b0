#include "tools/sim/train_run_folder.h"

#include <sys/stat.h>

#include <dirent.h>
#include <cstring>
#include <fstream>

#include "tools/common/files.h"
#include "tools/common/run_dir.h"

namespace rls::tools::sim {
namespace {

// A run file's temporary ("checkpoint.tmp", "args.tmp", ...): what a process killed while writing
// that file leaves. It is never read, and the next write of the file truncates it.
bool is_leftover_temporary(const char* name) {
  const size_t length = std::strlen(name);
  if (length <= 4 || std::strcmp(name + length - 4, ".tmp") != 0) return false;
  const std::string stem(name, length - 4);
  return RunDir::is_pre_checkpoint_file(stem) || stem == "checkpoint";
}

}  // namespace

// Whether `path` may hold a new run: missing, empty, or (with `allow_stale`) holding only the files
// of a run that stopped before its first checkpoint, which cannot be resumed. Those include the
// temporaries of a process killed while writing its args or its first checkpoint: without them
// here, --resume-or-start refused the folder such a kill left, though it holds nothing to resume.
bool directory_is_free(const std::string& path, bool allow_stale, bool* exists) {
  struct stat info;
  *exists = ::stat(path.c_str(), &info) == 0;
  if (!*exists) return true;
  if (!S_ISDIR(info.st_mode)) return false;
  DIR* dir = ::opendir(path.c_str());
  if (dir == nullptr) return false;
  bool free = true;
  while (dirent* entry = ::readdir(dir)) {
    const char* name = entry->d_name;
    if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
    if (!allow_stale || !(RunDir::is_pre_checkpoint_file(name) || is_leftover_temporary(name))) {
      free = false;
      break;
    }
  }
  ::closedir(dir);
  return free;
}

// The run's flags, one "name=value" a line, so --resume can take them back; `recorded` replaces
// or adds flags whose values the run settled (the demonstrations' folder, pairs and CRCs).
Status save_arguments(const Flags& flags,
                      const std::vector<std::pair<std::string, std::string>>& recorded,
                      const std::string& path) {
  std::string text;
  for (const auto& [name, value] : flags.given()) {
    bool replaced = false;
    for (const auto& entry : recorded)
      replaced |= entry.first == name;
    if (replaced || name == "resume" || name == "resume-or-start" || name == "quiet" ||
        name == "out") {
      continue;
    }
    text += name + '=' + value + '\n';
  }
  for (const auto& [name, value] : recorded)
    text += name + '=' + value + '\n';
  return write_text_atomically(path, text);
}

// Rebuilds argv from the saved arguments plus those given now (which win: e.g. more --epochs).
std::vector<std::string> merged_arguments(const std::string& path, int argc, char** argv) {
  std::vector<std::string> args = {argv[0]};
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> given_names;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) == 0) given_names.push_back(arg.substr(2, arg.find('=') - 2));
  }
  while (std::getline(in, line)) {
    const size_t equals = line.find('=');
    if (equals == std::string::npos) continue;
    const std::string name = line.substr(0, equals);
    bool overridden = false;
    for (const std::string& given : given_names)
      overridden |= given == name;
    if (!overridden) args.push_back("--" + line);
  }
  for (int i = 1; i < argc; ++i)
    args.push_back(argv[i]);
  return args;
}

// Keeps the rows of epochs 1..epochs of an existing scores.csv (a resumed run rewrites later ones).
// Each row is on the disk before the checkpoint of its epoch (train syncs it first), so a
// file with fewer whole rows than the checkpoint's epochs was damaged outside the run: refused,
// since resuming would leave those epochs out of the scores for good.
Status truncate_scores(const std::string& path, int64_t epochs) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!read_whole_file(path, &bytes, &error)) {
    return Status::Error(StatusCode::kIoError, "%s", error.c_str());
  }
  size_t kept = 0;
  int64_t rows = -1;  // the header is row 0
  while (rows < epochs) {
    const uint8_t* end =
        static_cast<const uint8_t*>(std::memchr(bytes.data() + kept, '\n', bytes.size() - kept));
    if (end == nullptr) break;  // only whole lines count: a torn last row is dropped
    kept = static_cast<size_t>(end - bytes.data()) + 1;
    ++rows;
  }
  if (rows < epochs) {
    return Status::Error(
        StatusCode::kDataLoss, "%s holds %lld whole rows, but the checkpoint is after epoch %lld",
        path.c_str(), static_cast<long long>(rows < 0 ? 0 : rows), static_cast<long long>(epochs));
  }
  if (kept == bytes.size()) return Status::Ok();  // nothing to drop: the file stays as it is
  return write_file_atomically(path, bytes.data(), kept);
}

}  // namespace rls::tools::sim
