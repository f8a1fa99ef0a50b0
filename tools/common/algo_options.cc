#include "tools/common/algo_options.h"

#include <string>
#include <vector>

#include "tools/common/run_options.h"

namespace rls::sim {
namespace {

// DQN's own flags: nothing in A2C reads them.
const std::vector<const char*> kDqnOnly = {"target-update",   "adaptive-rule", "adaptive-threshold",
                                           "eps-start",       "eps-end",       "eps-decay-steps",
                                           "replay-capacity", "replay-start",  "train-every",
                                           "batch",           "init-q-from-p", "optimizer"};
const std::vector<const char*> kA2cOnly = {"actors",       "rollout",       "value-coef",
                                           "entropy-coef", "max-grad-norm", "advantage-norm"};

}  // namespace

const char* algo_name(Algo algo) {
  return algo == Algo::kA2c ? "a2c" : "dqn";
}

std::vector<FlagSpec> algo_flag_specs() {
  return {
      {"algo", "dqn|a2c",
       "the learner: dqn (the paper's, default) or a2c (synchronous advantage actor-critic, no "
       "replay memory)"},
      {"actors", "N", "a2c: environments stepped in lock-step (1..256; default 16)"},
      {"rollout", "T", "a2c: steps of each actor between updates (1..256; default 5)"},
      {"value-coef", "C", "a2c: weight of the value's squared error (default 0.5)"},
      {"entropy-coef", "C", "a2c: weight of the policy's entropy bonus (default 0.01)"},
      {"max-grad-norm", "G", "a2c: clip the gradient's global norm to G, 0 for none (default 0.5)"},
      {"advantage-norm", "on|off",
       "a2c: scale each update's advantages to zero mean and unit variance (default off)"},
  };
}

bool read_algo_options(const Flags& flags, RunOptions* options) {
  RunOptions& o = *options;
  std::string text;
  if (!flags.choice("algo", {"dqn", "a2c"}, "dqn", &text)) return false;
  o.algo = text == "a2c" ? Algo::kA2c : Algo::kDqn;
  for (const char* name : o.algo == Algo::kA2c ? kDqnOnly : kA2cOnly) {
    if (flags.has(name)) {
      return flags.error(name, std::string("is for --algo ") +
                                   (o.algo == Algo::kA2c ? "dqn" : "a2c") +
                                   "; this run is --algo " + algo_name(o.algo));
    }
  }
  if (o.algo == Algo::kDqn) return true;
  models::A2cConfig& c = o.a2c;
  const models::AgentConfig& a = o.agent;
  c.actions = a.actions;
  c.history = a.history;
  c.shaping = a.shaping;
  c.gamma = a.gamma;
  c.seed = a.seed;
  c.potential = a.potential;
  c.max_demonstrations = a.max_demonstrations;
  int64_t value = 0;
  double real = 0;
  if (!flags.integer("actors", 1, models::kMaxActors, 16, &value)) return false;
  c.actors = static_cast<int>(value);
  if (!flags.integer("rollout", 1, models::kMaxRollout, 5, &value)) return false;
  c.rollout = static_cast<int>(value);
  if (!flags.real("value-coef", 0.0, 1000.0, 0.5, &real)) return false;
  c.loss.value_coef = static_cast<float>(real);
  if (!flags.real("entropy-coef", 0.0, 1000.0, 0.01, &real)) return false;
  c.loss.entropy_coef = static_cast<float>(real);
  if (!flags.real("max-grad-norm", 0.0, 1e9, 0.5, &real)) return false;
  c.max_grad_norm = static_cast<float>(real);
  if (!flags.on_off("advantage-norm", false, &c.loss.normalise_advantage)) return false;
  c.optimizer = models::a2c_optimizer_defaults();
  if (flags.has("lr")) c.optimizer.learning_rate = a.q_optimizer.learning_rate;
  return true;
}

}  // namespace rls::sim
