#include "tools/sim/demo_run.h"

#include <climits>
#include <cstdio>
#include <cstdlib>

namespace rls::tools::sim {

bool check_run_demos(const char* command, const Flags& flags, RunOptions& options,
                     DemoFolder* demos) {
  const std::string given = flags.text("demos", "");
  const char* resume = options.resume ? "--resume: " : "";
  // Recorded with symlinks resolved, so a resumed run finds the same files from anywhere.
  char resolved[PATH_MAX];
  const char* dir =
      ::realpath(options.demos.c_str(), resolved) != nullptr ? resolved : options.demos.c_str();
  const Status status = check_demo_folder(dir, options.agent.actions, demos);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s--demos %s: %s\n", command, resume, given.c_str(),
                 status.message());
    return false;
  }
  if (options.agent.history > 1 && !demos->has_episodes) {
    std::fprintf(stderr,
                 "%s: %s--demos %s: no %s, and a history of %d frames is built from each "
                 "episode's frames (rlshape-sim record writes it)\n",
                 command, resume, given.c_str(), kDemoEpisodesFile, options.agent.history);
    return false;
  }
  const char* changed = options.resume ? "the run was started with" : "--demos-pairs says";
  if (demos->pairs != options.demo_pairs) {
    std::fprintf(stderr, "%s: %s--demos %s: %s holds %s pairs, %s %s\n", command, resume,
                 given.c_str(), kDemoFramesFile, grouped(static_cast<uint64_t>(demos->pairs)).text,
                 changed, grouped(static_cast<uint64_t>(options.demo_pairs)).text);
    return false;
  }
  if (options.demo_crc32_known) {
    changed = options.resume ? "the run was started with" : "--demos-crc32 says";
    const struct {
      const char* file;
      uint32_t found, expected;
    } files[] = {{kDemoFramesFile, demos->frames_crc32, options.demo_frames_crc32},
                 {kDemoActionsFile, demos->actions_crc32, options.demo_actions_crc32}};
    for (const auto& f : files) {
      if (f.found == f.expected) continue;
      std::fprintf(stderr,
                   "%s: %s--demos %s: %s has CRC32 %08x, %s %08x (the demonstrations "
                   "changed)\n",
                   command, resume, given.c_str(), f.file, f.found, changed, f.expected);
      return false;
    }
  }
  options.demos = demos->dir;
  options.demo_crc32_known = true;
  options.demo_frames_crc32 = demos->frames_crc32;
  options.demo_actions_crc32 = demos->actions_crc32;
  return true;
}

std::vector<std::pair<std::string, std::string>> demo_arguments(const DemoFolder& demos) {
  return {{"demos", demos.dir},
          {"demos-pairs", std::to_string(demos.pairs)},
          {"demos-crc32", std::string(crc32_text(demos.frames_crc32).text) + "," +
                              crc32_text(demos.actions_crc32).text}};
}

}  // namespace rls::tools::sim
