#include "tools/sim/experiment_runs.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "tools/common/files.h"
#include "tools/common/run_dir.h"
#include "tools/sim/experiment.h"
#include "tools/sim/run_identity.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kCommand = "rlshape-sim experiment";

std::string parent_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == 0 ? "/" : path.substr(0, slash);
}

// A reused run as reused.txt names it: from the experiment folder
// (../<experiment>/<curve>/seed<k>), so the list stays true when the work folder is moved and says
// nothing of the machine's paths.
std::string from_experiment(const std::string& dir, const std::string& target) {
  const std::string root = parent_of(absolute_path(dir));
  const std::string prefix = root == "/" ? root : root + "/";
  if (target.compare(0, prefix.size(), prefix) == 0) return "../" + target.substr(prefix.size());
  return target;  // a link made by hand to somewhere else: only its absolute path says where
}

}  // namespace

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

std::string command_line(const ExperimentRun& run) {
  std::string line;
  for (const std::string& arg : run.argv)
    line += (line.empty() ? "" : " ") + shell_quote(arg);
  return line;
}

void resolve_reuse(const std::string& dir, bool reuse, std::FILE* report, ExperimentRun* run) {
  const std::string root = parent_of(dir);
  struct stat info;
  if (::lstat(run->dir.c_str(), &info) == 0) {
    if (!S_ISLNK(info.st_mode)) return;  // its own run
    char target[4096];
    const ssize_t n = ::readlink(run->dir.c_str(), target, sizeof(target) - 1);
    if (n <= 0) return;
    target[n] = '\0';
    run->reused_from =
        absolute_path(target[0] == '/' ? std::string(target) : parent_of(run->dir) + "/" + target);
  } else {
    if (!reuse) return;
    const std::vector<std::string> same = find_identical_runs(root, dir, run->identity);
    if (same.empty()) return;
    const std::string target = absolute_path(same[0]);
    // Relative, so the work folder can be moved or mounted elsewhere as a whole.
    const std::string link = "../.." + target.substr(absolute_path(root).size());
    if (::symlink(link.c_str(), run->dir.c_str()) != 0) {
      std::fprintf(stderr, "%s: cannot link %s to %s (%s); training it here\n", kCommand,
                   run->dir.c_str(), target.c_str(), std::strerror(errno));
      return;
    }
    run->reused_from = target;
  }
  ExperimentManifest owner;
  std::string error;
  run->owner_epochs =
      read_manifest(parent_of(parent_of(run->reused_from)), &owner, &error) ? owner.epochs : 0;
  std::fprintf(report, "reusing %s seed %d: the identical run %s (%lld epochs recorded)\n",
               run->curve.c_str(), run->seed, run->reused_from.c_str(),
               static_cast<long long>(recorded_epochs(run->reused_from)));
}

bool write_reuse_list(const std::string& dir, const std::vector<ExperimentRun>& runs) {
  std::string list;
  for (const ExperimentRun& run : runs) {
    if (!run.reused_from.empty()) {
      list += run.curve + "/seed" + std::to_string(run.seed) + " -> " +
              from_experiment(dir, run.reused_from) + "\n";
    }
  }
  const std::string path = dir + "/reused.txt";
  if (list.empty()) return ::unlink(path.c_str()) == 0 || errno == ENOENT;
  return write_text_atomically(path, list).ok();
}

int emit_commands(const std::string& dir, const std::string& job_name,
                  const std::vector<ExperimentRun>& runs, int64_t epochs, int threads,
                  const std::string& slurm_path) {
  std::string lines;
  int count = 0;
  for (const ExperimentRun& run : runs) {
    if (!run.reused_from.empty() && run.owner_epochs >= epochs) {
      std::fprintf(stderr, "%s: %s seed %d is %s, trained by its own experiment's commands\n",
                   kCommand, run.curve.c_str(), run.seed, run.reused_from.c_str());
      continue;
    }
    lines += command_line(run) + "\n";
    ++count;
  }
  const std::string commands_path = dir + "/commands.txt";
  if (!write_text_atomically(commands_path, lines).ok()) {
    std::fprintf(stderr, "%s: cannot write %s\n", kCommand, commands_path.c_str());
    return 1;
  }
  if (slurm_path.empty()) {
    std::fputs(lines.c_str(), stdout);
    return 0;
  }
  if (count == 0) {
    std::fprintf(stderr, "%s: no run to submit (every run is reused); %s not written\n", kCommand,
                 slurm_path.c_str());
    return 0;
  }
  std::string script;
  script += "#!/bin/bash\n";
  script += "# Written by rlshape-sim experiment: array task N runs line N of " + commands_path +
            "\n# (train --resume-or-start: a preempted, requeued task continues from its "
            "checkpoint).\n";
  script += "#SBATCH --job-name=" + job_name + "\n";
  script += "#SBATCH --array=1-" + std::to_string(count) + "\n";
  script += "#SBATCH --ntasks=1\n";
  script += "#SBATCH --cpus-per-task=" + std::to_string(threads) + "\n";
  script += "#SBATCH --output=" + dir + "/slurm-%A_%a.out\n";
  script += "#SBATCH --open-mode=append\n";
  script += "#SBATCH --requeue\n";
  script += "set -euo pipefail\n";
  script += "line=$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" " + shell_quote(commands_path) + ")\n";
  script += "[ -n \"$line\" ] || { echo \"no line ${SLURM_ARRAY_TASK_ID} in " + commands_path +
            "\" >&2; exit 1; }\n";
  script += "eval \"exec $line\"\n";
  if (!write_text_atomically(slurm_path, script).ok() || ::chmod(slurm_path.c_str(), 0755) != 0) {
    std::fprintf(stderr, "%s: cannot write %s\n", kCommand, slurm_path.c_str());
    return 1;
  }
  std::printf("wrote %s: an array of %d tasks over %s; submit it with: sbatch %s\n",
              slurm_path.c_str(), count, commands_path.c_str(), slurm_path.c_str());
  return 0;
}

}  // namespace rls::tools::sim
