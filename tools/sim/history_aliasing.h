// How far a history of K frames tells a task's states apart (rlshape-sim aliasing): the stacks an
// agent of history K sees along the teacher's routes from every state and along a random walk
// from the start (the epsilon = 1 agent of the first epochs), and how many of those visits show
// a stack that another state shows too ("shared"), or that a state where the teacher acts
// otherwise shows ("conflicting": no policy on stacks can act right in both). Stacks follow the
// training's rule: an episode's first frame fills all K, then each step's frame pushes out the
// oldest. Host code (tools).
#pragma once

#include <cstdint>

#include "runtime/status.h"
#include "tools/common/task.h"

namespace rls::tools::sim {

struct StackAliasing {
  int64_t visits = 0;       // steps where an action is chosen (the goal is not counted)
  int64_t distinct = 0;     // distinct stacks among them
  int64_t shared = 0;       // visits whose stack more than one state shows
  int64_t conflicting = 0;  // visits whose stack states with different teacher actions show
};

struct AliasingReport {
  int32_t states = 0;
  int64_t distinct_views = 0;  // distinct frames of all states
  StackAliasing routes;        // the teacher's route from every state
  StackAliasing walk;          // the random walk
};

// `task` bound (its teachers' tables); `walk_steps` random actions from the start, an episode
// ending at the goal or after `episode_steps` steps (the protocol's epoch). Its state is left
// wherever the walk ended.
Status measure_stack_aliasing(Task& task, int history, int64_t walk_steps, int64_t episode_steps,
                              uint64_t seed, AliasingReport* out);

}  // namespace rls::tools::sim
