#include "tools/common/run_options.h"

#include <cctype>
#include <string>

#include "runtime/host/demo_folder.h"
#include "tools/common/kernel_choice.h"

namespace rls::tools {

std::vector<FlagSpec> run_flag_specs(bool with_output_flags) {
  std::vector<FlagSpec> specs = task_flag_specs();
  const std::vector<FlagSpec> run_specs = {
      {"shaping", "on|off", "shape rewards with the potential network P (default on)"},
      {"target-update", "adaptive|K", "adaptive target updates, or copy every K gradient steps"},
      {"adaptive-rule", "sum|code|mean", "how the adaptive rule reduces the loss (default sum)"},
      {"adaptive-threshold", "X", "loss threshold of the adaptive rule (default 0.02)"},
      {"eps-start", "E", "initial epsilon (0..1; default 1.0)"},
      {"eps-end", "E", "final epsilon (0..1; default 0.1)"},
      {"eps-decay-steps", "S", "environment steps of the linear epsilon decay (default 100000)"},
      {"epochs", "N", "epochs to train (default 1000)"},
      {"steps-per-epoch", "S", "training steps per epoch (default 2500)"},
      {"test-steps", "S", "greedy steps of each test session (default 100)"},
      {"seed", "S", "random seed (default 1)"},
      {"threads", "T", "worker threads for the GEMMs (1..64; default 1)"},
      {"kernels", kKernelChoices, "kernel path (default: the best this CPU has, or RLS_KERNELS)"},
      {"replay-capacity", "N", "replay transitions (default 1000000)"},
      {"replay-start", "N", "transitions before learning starts (default 500)"},
      {"train-every", "N", "environment steps per gradient step (default 4)"},
      {"batch", "N", "minibatch size (1..256; default 32)"},
      {"gamma", "G", "discount (default 0.99)"},
      {"lr", "X",
       "learning rate of Q's optimiser (default 0.00025; --algo a2c: 0.0003; a3c: 0.0001)"},
      {"optimizer", "rmsprop|adam", "Q's optimiser (default rmsprop: centred, DeepMind's)"},
      {"init-q-from-p", "on|off", "start Q from P's weights, as the reference code does (off)"},
      {"demo-episodes", "N", "teacher episodes for P (default 5)"},
      {"p-epochs", "N", "training epochs of P (default 50)"},
      {"history", "K",
       "frames the agent sees, the last K stacked as conv1's channels, oldest first; an "
       "episode's first frame fills the history at its start (1..8; default 1, the paper's "
       "single frame; the Nature DQN's is 4)"},
  };
  specs.insert(specs.end(), run_specs.begin(), run_specs.end());
  const std::vector<FlagSpec> algo_specs = algo_flag_specs();
  specs.insert(specs.end(), algo_specs.begin(), algo_specs.end());
  if (with_output_flags) {
    specs.push_back({"out", "DIR", "run directory (required; must be new or empty)"});
    specs.push_back({"resume", nullptr, "continue the run in --out from its checkpoint"});
    specs.push_back({"resume-or-start", nullptr,
                     "resume from the checkpoint in --out if there is one, else start the run"});
    specs.push_back({"quiet", nullptr, "print nothing but errors"});
    specs.push_back({"demos", "DIR",
                     "P learns from DIR/frames.npy and DIR/actions.npy instead of the teacher"});
    specs.push_back({"demos-pairs", "N",
                     "the pairs --demos must hold (the run's args record it; --resume checks it)"});
    specs.push_back({"demos-crc32", "F,A",
                     "CRC32 of frames.npy and actions.npy that --demos must have (recorded "
                     "likewise)"});
  }
  return specs;
}

std::vector<models::CheckpointField> checkpoint_task_fields(const RunOptions& options) {
  // Not the thread count: results do not depend on it, so a run may resume with another.
  std::vector<models::CheckpointField> fields = {
      {"grid_size", static_cast<double>(options.task.grid.size)},
      {"steps_per_epoch", static_cast<double>(options.protocol.steps_per_epoch)},
      {"test_steps", static_cast<double>(options.protocol.test_steps)},
      {"demo_episodes", static_cast<double>(options.demo_episodes)},
      {"p_epochs", static_cast<double>(options.agent.potential.epochs)},
  };
  // Only the maps' tasks carry these, so the grid's checkpoints keep their fields. An external
  // task carries none of its own either: its run's args name the program and its hello (checked
  // on --resume), and a program serving the grid gives that grid's checkpoint byte for byte.
  if (options.task.task->checkpoint_id != 0) {
    fields.push_back({"task", static_cast<double>(options.task.task->checkpoint_id)});
    fields.push_back({"map_crc32", static_cast<double>(options.task.map_crc32)});
  }
  // Only runs from --demos carry these, so the teacher's runs keep their checkpoints' fields.
  if (!options.demos.empty()) {
    fields.push_back({"demo_pairs", static_cast<double>(options.demo_pairs)});
    fields.push_back({"demo_frames_crc32", static_cast<double>(options.demo_frames_crc32)});
    fields.push_back({"demo_actions_crc32", static_cast<double>(options.demo_actions_crc32)});
  }
  return fields;
}

std::string target_update_text(const models::AgentConfig& agent) {
  if (agent.target_update == models::TargetUpdate::kStatic) {
    return "static(" + std::to_string(agent.target_period) + ")";
  }
  return std::string("adaptive(") + models::adaptive_rule_name(agent.adaptive_rule) + ")";
}

int32_t stack_capacity(const models::AgentConfig& agent, int32_t states) {
  // A history of K frames is a walk of K states, each the one before it after one of the actions
  // or (before an episode's start) the same: at most states * (actions + 1)^(K - 1) distinct
  // stacks. The replay never holds more than two a transition, the state the agent is in and the
  // one it has just stored before the oldest transition gives its two back.
  const int64_t held = 2 * agent.replay.capacity + 2;
  const int64_t limit = held < (int64_t{1} << 28) ? held : (int64_t{1} << 28);
  int64_t stacks = states;
  for (int k = 1; k < agent.history && stacks < limit; ++k)
    stacks *= agent.actions + 1;
  return static_cast<int32_t>(stacks < limit ? stacks : limit);
}

namespace {

// "1a2b3c4d,5e6f7a8b": eight hex digits for each file.
bool parse_crc_pair(const std::string& text, uint32_t* frames, uint32_t* actions) {
  if (text.size() != 17 || text[8] != ',') return false;
  for (size_t i = 0; i < text.size(); ++i) {
    if (i != 8 && !std::isxdigit(static_cast<unsigned char>(text[i]))) return false;
  }
  *frames = static_cast<uint32_t>(std::stoul(text.substr(0, 8), nullptr, 16));
  *actions = static_cast<uint32_t>(std::stoul(text.substr(9), nullptr, 16));
  return true;
}

// --demos and its recorded companions: the folder, its pair count (from the run's record, else
// from the two headers) and the CRCs when recorded. Files are read whole later, by train.
bool read_demo_options(const Flags& flags, RunOptions& o) {
  for (const char* companion : {"demos-pairs", "demos-crc32"}) {
    if (flags.has(companion) && !flags.has("demos")) {
      return flags.error(companion, "needs --demos DIR");
    }
  }
  if (!flags.has("demos")) return true;
  if (flags.has("demo-episodes")) {
    return flags.error("demos", "and --demo-episodes both choose P's demonstrations: give one");
  }
  if (!models::uses_potential(o.agent)) {
    return flags.error("demos", "needs --shaping on: without shaping P is not trained");
  }
  const std::string given = flags.text("demos", "");
  if (given.empty()) return flags.error("demos", "needs a folder");
  o.demos = given;
  o.demo_episodes = 0;
  if (flags.has("demos-pairs")) {
    if (!flags.integer("demos-pairs", 1, kMaxDemoPairs, 1, &o.demo_pairs)) return false;
  } else {
    const Status status = read_demo_pairs(o.demos.c_str(), &o.demo_pairs);
    if (!status.ok()) return flags.error("demos", given + ": " + status.message());
  }
  if (flags.has("demos-crc32")) {
    if (!parse_crc_pair(flags.text("demos-crc32", ""), &o.demo_frames_crc32,
                        &o.demo_actions_crc32)) {
      return flags.error("demos-crc32", "'" + flags.text("demos-crc32", "") +
                                            "' is not two CRC32s in hex (1a2b3c4d,5e6f7a8b)");
    }
    o.demo_crc32_known = true;
  }
  return true;
}

// --target-update, --adaptive-rule and --adaptive-threshold.
bool read_target_update(const Flags& flags, models::AgentConfig& a) {
  int64_t value = 0;
  double real = 0;
  std::string text = flags.text("target-update", "adaptive");
  if (text == "adaptive") {
    a.target_update = models::TargetUpdate::kAdaptive;
  } else {
    if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
      return flags.error("target-update",
                         "'" + text + "' is not adaptive or a period 1..1000000000");
    }
    if (!flags.integer("target-update", 1, 1000000000, 500, &value)) return false;
    a.target_update = models::TargetUpdate::kStatic;
    a.target_period = value;
  }
  if (!flags.choice("adaptive-rule", {"sum", "code", "mean"}, "sum", &text)) return false;
  a.adaptive_rule = text == "sum"    ? models::AdaptiveRule::kSum
                    : text == "code" ? models::AdaptiveRule::kCode
                                     : models::AdaptiveRule::kMean;
  if (flags.has("adaptive-rule") && a.target_update == models::TargetUpdate::kStatic) {
    return flags.error("adaptive-rule", "needs --target-update adaptive");
  }
  if (!flags.real("adaptive-threshold", 0.0, 1e6, 0.02, &real)) return false;
  a.adaptive_threshold = static_cast<float>(real);
  return true;
}

// Exploration, the protocol's lengths, the seed, the threads and the kernel path.
bool read_schedule(const Flags& flags, RunOptions& o) {
  models::AgentConfig& a = o.agent;
  int64_t value = 0;
  double real = 0;
  if (!flags.real("eps-start", 0.0, 1.0, 1.0, &real)) return false;
  a.epsilon_start = static_cast<float>(real);
  if (!flags.real("eps-end", 0.0, 1.0, 0.1, &real)) return false;
  a.epsilon_end = static_cast<float>(real);
  if (!flags.integer("eps-decay-steps", 1, int64_t{1} << 40, 100000, &a.epsilon_decay_steps)) {
    return false;
  }
  if (!flags.integer("epochs", 1, 10000000, 1000, &o.epochs)) return false;
  if (!flags.integer("steps-per-epoch", 1, 100000000, 2500, &o.protocol.steps_per_epoch)) {
    return false;
  }
  if (!flags.integer("test-steps", 1, 1000000, 100, &value)) return false;
  o.protocol.test_steps = static_cast<int>(value);
  if (!flags.integer("seed", 0, INT64_MAX, 1, &value)) return false;
  a.seed = static_cast<uint64_t>(value);
  if (!flags.integer("threads", 1, 64, 1, &value)) return false;
  o.threads = static_cast<int>(value);
  if (flags.has("kernels")) {
    o.kernels = flags.text("kernels", "");
    std::string why;
    if (!check_kernel_name(o.kernels, &why)) return flags.error("kernels", why);
  }
  return true;
}

// The replay, the minibatch, the optimiser, P's training and the frames of history.
bool read_learning(const Flags& flags, RunOptions& o) {
  models::AgentConfig& a = o.agent;
  int64_t value = 0;
  double real = 0;
  std::string text;
  if (!flags.integer("replay-capacity", 1, int64_t{1} << 31, 1000000, &a.replay.capacity)) {
    return false;
  }
  if (!flags.integer("replay-start", 1, int64_t{1} << 40, 500, &a.replay_start)) return false;
  if (!flags.integer("train-every", 1, 1000000, 4, &value)) return false;
  a.train_every = static_cast<int>(value);
  if (!flags.integer("batch", 1, models::TransitionBatch::kMaxBatch, 32, &value)) return false;
  a.batch = static_cast<int>(value);
  if (!flags.real("gamma", 0.0, 1.0, 0.99, &real)) return false;
  a.gamma = static_cast<float>(real);
  if (!flags.choice("optimizer", {"rmsprop", "adam"}, "rmsprop", &text)) return false;
  a.q_optimizer = text == "rmsprop" ? models::centred_rmsprop_defaults() : models::adam_defaults();
  if (!flags.real("lr", 1e-9, 10.0, a.q_optimizer.learning_rate, &real)) return false;
  a.q_optimizer.learning_rate = static_cast<float>(real);
  if (!flags.on_off("init-q-from-p", false, &a.init_q_from_p)) return false;
  if (!flags.integer("demo-episodes", 1, 1000, 5, &value)) return false;
  o.demo_episodes = static_cast<int32_t>(value);
  if (!flags.integer("p-epochs", 1, 100000, 50, &value)) return false;
  a.potential.epochs = static_cast<int>(value);

  if (!flags.integer("history", 1, models::layers::kMaxHistory, 1, &value)) return false;
  a.history = static_cast<int>(value);
  return true;
}

// The sizes the task decides: its states and actions, the stack slots, the demonstrations.
bool size_for_task(const Flags& flags, RunOptions& o) {
  models::AgentConfig& a = o.agent;
  // One frame slot per distinct state of the task holds every image it can show.
  Task task;
  if (!task.create(o.task).ok()) return flags.error("task", "cannot be made from these flags");
  // A program that does not bound its distinct frames (hello: 0 states) may show a new one every
  // step: two a transition, as the stacks' bound below.
  const int64_t unbounded = 2 * a.replay.capacity + 2;
  const int32_t states = task.state_count() > 0
                             ? task.state_count()
                             : static_cast<int32_t>(unbounded < (1 << 28) ? unbounded : (1 << 28));
  a.replay.frame_capacity = states;
  a.actions = task.action_count();
  a.replay.stack_capacity = a.history > 1 ? stack_capacity(a, states) : 0;
  a.max_demonstrations = 0;
  if (!read_demo_options(flags, o)) return false;
  if (!o.demos.empty()) {
    a.max_demonstrations = static_cast<int32_t>(o.demo_pairs);
  } else if (models::uses_potential(a)) {
    int32_t route = 0;
    const Status status = teacher_route_length(o.task, &route);
    if (!status.ok()) return flags.error("task", status.message());
    const int64_t pairs = int64_t{o.demo_episodes} * route;
    if (pairs > 1000000) {
      return flags.error("demo-episodes", std::to_string(o.demo_episodes) + " gives " +
                                              std::to_string(pairs) +
                                              " demonstration frames, more than 1000000");
    }
    a.max_demonstrations = static_cast<int32_t>(pairs);
  }
  return true;
}

}  // namespace

bool read_run_options(const Flags& flags, RunOptions* options) {
  RunOptions& o = *options;
  if (!read_task_choice(flags, &o.task)) return false;
  if (!flags.on_off("shaping", true, &o.agent.shaping)) return false;
  if (!read_target_update(flags, o.agent) || !read_schedule(flags, o) || !read_learning(flags, o) ||
      !size_for_task(flags, o) || !read_algo_options(flags, &o)) {
    return false;
  }
  o.out = flags.text("out", "");
  o.resume = flags.has("resume");
  o.quiet = flags.has("quiet");
  return true;
}

}  // namespace rls::tools
