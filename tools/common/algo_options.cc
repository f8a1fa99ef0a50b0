#include "tools/common/algo_options.h"

#include <string>
#include <vector>

#include "models/a3c.h"
#include "tools/common/run_options.h"

namespace rls::tools {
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
  switch (algo) {
    case Algo::kA2c:
      return "a2c";
    case Algo::kA3c:
      return "a3c";
    case Algo::kDqn:
      break;
  }
  return "dqn";
}

bool is_actor_critic(Algo algo) {
  return algo == Algo::kA2c || algo == Algo::kA3c;
}

std::vector<FlagSpec> algo_flag_specs() {
  return {
      {"algo", "dqn|a2c|a3c",
       "the learner: dqn (the paper's, default), a2c (synchronous advantage actor-critic, no "
       "replay memory) or a3c (asynchronous: --actors learner threads updating shared "
       "parameters; not bit-reproducible, and a resumed run is not identical to one never "
       "stopped)"},
      {"actors", "N",
       "a2c: environments stepped in lock-step (1..256; default 16); a3c: learner threads, each "
       "with its own environment (1..64; default 16)"},
      {"rollout", "T", "a2c, a3c: steps of each actor between updates (1..256; default 5)"},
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
  if (!flags.choice("algo", {"dqn", "a2c", "a3c"}, "dqn", &text)) return false;
  o.algo = text == "a2c" ? Algo::kA2c : text == "a3c" ? Algo::kA3c : Algo::kDqn;
  const bool actor_critic = is_actor_critic(o.algo);
  for (const char* name : actor_critic ? kDqnOnly : kA2cOnly) {
    if (flags.has(name)) {
      return flags.error(name, std::string("is for --algo ") +
                                   (actor_critic ? "dqn" : "a2c or a3c") + "; this run is --algo " +
                                   algo_name(o.algo));
    }
  }
  if (!actor_critic) return true;
  const bool a3c = o.algo == Algo::kA3c;
  // A3C's learners run their kernels on their own threads; a pool beside them would share one
  // set of workers between all of them.
  if (a3c && flags.has("threads")) {
    return flags.error("threads", "is the kernels' pool; --algo a3c's threads are its --actors");
  }
  // One learner, one environment: an external program is one process.
  if (a3c && o.task.task->single_environment) {
    return flags.error("algo", std::string("a3c needs an environment per learner; --task ") +
                                   o.task.task->name + " has one");
  }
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
  if (!flags.integer("actors", 1, a3c ? models::kMaxA3cLearners : models::kMaxActors, 16, &value)) {
    return false;
  }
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
  c.optimizer = a3c ? models::a3c_optimizer_defaults() : models::a2c_optimizer_defaults();
  if (flags.has("lr")) c.optimizer.learning_rate = a.q_optimizer.learning_rate;
  return true;
}

}  // namespace rls::tools
