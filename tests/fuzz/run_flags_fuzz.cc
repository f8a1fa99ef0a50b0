// libFuzzer target for the command line of a training run: the input split at NUL bytes is the
// argv of `rlshape-sim train` after its name, parsed by Flags with run_flag_specs and checked by
// read_run_options (which reads --task, --grid and --map through task.cc). What they accept must
// be a configuration the agent plans without error, with every value in its documented range,
// and must come back the same when the flags as given are parsed again in --name=value form (how
// a run's args file records them for --resume). A scratch folder holds a map file (small.map) and
// a demonstration folder (demos), which inputs name by those names; arguments with a '/' are
// skipped so that no other file of the machine is read.
#include <sys/stat.h>
#include <unistd.h>

#include <climits>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "models/agent.h"
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/run_options.h"

namespace {

void require(bool condition) {
  if (!condition) __builtin_trap();
}

std::string scratch_folder;  // absolute: the process never changes its working directory

// libFuzzer reads and writes the corpus folders it was given, relative ones included, between
// inputs: a target that moved the working directory would lose them. The two files an input may
// name ("small.map", "demos") are taken from the scratch folder by their absolute paths instead.
std::string in_scratch(const std::string& name) {
  return scratch_folder + "/" + name;
}

void remove_scratch_folder() {
  ::unlink(in_scratch("small.map").c_str());
  ::unlink(in_scratch("demos/frames.npy").c_str());
  ::unlink(in_scratch("demos/actions.npy").c_str());
  ::rmdir(in_scratch("demos").c_str());
  ::rmdir(scratch_folder.c_str());
}

void make_scratch_folder() {
  const char* tmp = std::getenv("TMPDIR");
  std::string dir =
      std::string(tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp") + "/rls_flags_fuzz_XXXXXX";
  if (::mkdtemp(&dir[0]) == nullptr) std::abort();
  char resolved[PATH_MAX];
  if (::realpath(dir.c_str(), resolved) == nullptr) std::abort();
  scratch_folder = resolved;
  std::atexit(remove_scratch_folder);
  static const char kMap[] = "#####\n#S..#\n#.#G#\n#####\n";
  FILE* map = std::fopen(in_scratch("small.map").c_str(), "wb");
  if (map == nullptr || std::fwrite(kMap, 1, sizeof(kMap) - 1, map) != sizeof(kMap) - 1) {
    std::abort();
  }
  std::fclose(map);
  if (::mkdir(in_scratch("demos").c_str(), 0700) != 0) std::abort();
  std::vector<uint8_t> frames(2 * rls::kFrameBytes, 0);
  frames[rls::kFrameBytes] = 255;
  const int32_t actions[2] = {1, 3};
  if (!rls::write_demo_folder(in_scratch("demos").c_str(), frames.data(), actions, 2, nullptr)
           .ok()) {
    std::abort();
  }
}

// An argument naming one of the scratch files, alone or as --flag=NAME, names it by its path.
void localise(std::string* arg) {
  for (const char* name : {"small.map", "demos"}) {
    const std::string n = name;
    if (*arg == n) {
      *arg = in_scratch(n);
    } else if (arg->size() > n.size() + 3 && arg->compare(0, 2, "--") == 0 &&
               arg->compare(arg->size() - n.size() - 1, n.size() + 1, "=" + n) == 0) {
      *arg = arg->substr(0, arg->size() - n.size()) + in_scratch(n);
    }
  }
}

// Everything read_run_options decides, as text, to compare two parses.
std::string describe(const rls::tools::RunOptions& o) {
  std::ostringstream s;
  const rls::models::AgentConfig& a = o.agent;
  s << o.task.task->name << ' ' << o.task.grid.size << ' ' << o.task.map_source << ' '
    << o.task.map_crc32 << ' ' << o.task.views_crc32 << ' ' << o.task.wall_tags << ' ' << a.actions
    << ' ' << a.batch << ' ' << a.gamma << ' ' << a.replay.capacity << ' '
    << a.replay.frame_capacity << ' ' << a.replay_start << ' ' << a.epsilon_start << ' '
    << a.epsilon_end << ' ' << a.epsilon_decay_steps << ' ' << a.train_every << ' '
    << static_cast<int>(a.target_update) << ' ' << a.target_period << ' '
    << static_cast<int>(a.adaptive_rule) << ' ' << a.adaptive_threshold << ' '
    << static_cast<int>(a.q_optimizer.kind) << ' ' << a.q_optimizer.learning_rate << ' '
    << a.shaping << ' ' << a.init_q_from_p << ' ' << a.potential.epochs << ' '
    << a.max_demonstrations << ' ' << a.seed << ' ' << o.epochs << ' ' << o.threads << ' '
    << o.kernels << ' ' << o.demo_episodes << ' ' << o.demos << ' ' << o.demo_pairs << ' '
    << o.demo_crc32_known << ' ' << o.demo_frames_crc32 << ' ' << o.demo_actions_crc32 << ' '
    << o.protocol.steps_per_epoch << ' ' << o.protocol.test_steps << ' ' << o.out << ' ' << o.resume
    << ' ' << o.quiet;
  for (const rls::models::CheckpointField& f : rls::tools::checkpoint_task_fields(o))
    s << ' ' << f.name << '=' << f.value;
  return s.str();
}

bool parse(const std::vector<std::string>& args, rls::tools::Flags* flags,
           rls::tools::RunOptions* options) {
  std::vector<char*> argv;
  std::string name = "train";
  argv.push_back(&name[0]);
  std::vector<std::string> copies = args;
  for (std::string& arg : copies)
    argv.push_back(&arg[0]);
  argv.push_back(nullptr);
  flags->set_error_stream(nullptr);
  if (!flags->parse(static_cast<int>(argv.size()) - 1, argv.data())) return false;
  if (flags->help_requested()) return false;
  return rls::tools::read_run_options(*flags, options);
}

void check_ranges(const rls::tools::RunOptions& o) {
  const rls::models::AgentConfig& a = o.agent;
  require(a.actions >= 1 && a.batch >= 1 && a.batch <= rls::models::TransitionBatch::kMaxBatch);
  require(a.gamma >= 0.0f && a.gamma <= 1.0f);
  require(a.epsilon_start >= 0.0f && a.epsilon_start <= 1.0f);
  require(a.epsilon_end >= 0.0f && a.epsilon_end <= 1.0f);
  require(a.replay.capacity >= 1 && a.replay.frame_capacity >= 1 && a.replay_start >= 1);
  require(a.q_optimizer.learning_rate > 0.0f);
  require(o.epochs >= 1 && o.threads >= 1 && o.threads <= 64);
  require(o.protocol.steps_per_epoch >= 1 && o.protocol.test_steps >= 1);
  require(!rls::models::uses_potential(a) || a.max_demonstrations >= 1);
  require(o.demos.empty() || (a.shaping && o.demo_pairs >= 1 && o.demo_episodes == 0));
  if (o.task.task != &rls::tools::kGridTask) {
    const rls::NavMap& m = o.task.map;
    require(m.inside(m.start_x, m.start_y) && m.inside(m.goal_x, m.goal_y));
  }
  rls::Plan plan;
  rls::models::Agent::plan(a, plan);
  require(plan.status().ok());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool made = (make_scratch_folder(), true);
  (void)made;
  std::vector<std::string> args;
  std::string current;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == '/') return 0;
    if (data[i] == '\0') {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(static_cast<char>(data[i]));
    }
  }
  if (size > 0) args.push_back(current);
  if (args.size() > 64) return 0;
  for (std::string& arg : args)
    localise(&arg);

  const std::vector<rls::tools::FlagSpec> specs = rls::tools::run_flag_specs(true);
  rls::tools::Flags flags("train", specs);
  rls::tools::RunOptions options;
  if (!parse(args, &flags, &options)) return 0;
  check_ranges(options);

  // The flags as a run's args record them, parsed again: the same run.
  std::vector<std::string> recorded;
  for (const auto& given : flags.given()) {
    bool is_switch = false;
    for (const rls::tools::FlagSpec& spec : specs) {
      if (given.first == spec.name) is_switch = spec.value == nullptr;
    }
    recorded.push_back(is_switch ? "--" + given.first : "--" + given.first + "=" + given.second);
  }
  rls::tools::Flags again_flags("train", specs);
  rls::tools::RunOptions again;
  require(parse(recorded, &again_flags, &again));
  require(describe(options) == describe(again));
  return 0;
}
