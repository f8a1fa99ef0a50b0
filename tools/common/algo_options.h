// --algo dqn|a2c|a3c and the actor-critics' flags, beside the run options (run_options.h) they
// extend: a flag that belongs to the other algorithm is refused by name, so no run silently
// ignores what it was given.
#pragma once

#include <vector>

#include "tools/common/flags.h"

namespace rls::tools {

struct RunOptions;

enum class Algo { kDqn = 0, kA2c = 1, kA3c = 2 };
const char* algo_name(Algo algo);

std::vector<FlagSpec> algo_flag_specs();

// Reads --algo and the actor-critic's flags into options->algo and options->a2c (A3C's too: its
// actors are the learner threads; it takes the task's
// actions, the history, shaping, gamma, the seed, P's settings and the demonstrations' room from
// options->agent, read before); false after a one-line error.
bool is_actor_critic(Algo algo);
bool read_algo_options(const Flags& flags, RunOptions* options);

}  // namespace rls::tools
