// The inputs a network of K frames of history (--history K) sees on a task, for what checks or
// calibrates an exported network at K > 1 (rlshape-export's int8 calibration, eval, the
// firmware's table). At K > 1 "every state" is no longer a set of inputs: an input is the last K
// frames, so what the task shows depends on the way there. The inputs used are those of two walks
// from the start: the teacher's route (what a trained agent should follow) and a random walk of
// uniform actions, seeded, so the same on every machine (the states a poorer policy visits, with
// their turns back and bumps into walls). Along a walk the stacks follow the training's rule: an
// episode's first frame fills all K, then each step's frame pushes out the oldest. Host code.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "models/export/int8_calibration.h"
#include "runtime/status.h"
#include "tools/common/task.h"

namespace rls::tools {

// The random walk's seed: one constant, so a file's calibration and its checks see the same walk.
constexpr uint64_t kRandomWalkSeed = 20240417;

// The steps of a walk where an action is chosen: each one's observation and whether it starts an
// episode. The first route_steps are the teacher's route, the rest the random walk.
struct TaskWalk {
  std::vector<uint8_t> frames;         // steps() x kFrameBytes
  std::vector<uint8_t> episode_start;  // 1 at each episode's first step
  std::vector<int64_t> states;         // Environment::state_id() (the grid's cell number)
  int route_steps = 0;
  int steps() const { return static_cast<int>(episode_start.size()); }
};

// The teacher's route from the start (route_length() steps, the goal not included: no action is
// chosen there), then `random_steps` uniformly random actions from the start, each arrival at
// the goal ending the episode and the next step starting one at the start again. `task` must be
// bound (Task::bind: the teachers' tables); its state is left wherever the walk ended.
Status walk_task(Task& task, int random_steps, uint64_t seed, TaskWalk* out);

// Step `step`'s input as conv1 reads it: the last `history` frames up to it by the episode-start
// rule, interleaved NHWC (pixel by pixel, oldest first); layers::input_count(history) bytes.
void walk_stack(const TaskWalk& walk, int history, int step, uint8_t* out);
// Every step's input, one after the other.
void walk_stacks(const TaskWalk& walk, int history, std::vector<uint8_t>* inputs);

// Makes and binds the chosen task, then walks it as walk_task does (tools that have no bound task
// of their own).
Status walk_task_choice(const TaskChoice& choice, int random_steps, uint64_t seed, TaskWalk* out);

// The int8 export calibrated on the inputs the network sees: at K = 1 every state's frame as
// build_rlsw_calibrated_on_task gives them (the same bytes as before the history existed); at
// K > 1 the stacks of the teacher's route and of a random walk of `wanted` steps (0: as many as
// the task has states, at most kMaxCalibrationStates). A task whose states cannot be chosen (an
// external program's) is walked at K = 1 too, through the program: the frames of its teacher's
// route (none without a teacher) and of the random walk. *inputs says what was used ("25 of 25
// states", "32 stacks of 4 frames: the teacher's route (7) and a random walk (25)", "32 frames of
// the walks: ...").
Status build_rlsw_calibrated_for_history(const float* parameters, int actions, int history,
                                         const TaskChoice& task, int64_t wanted,
                                         std::vector<uint8_t>* out,
                                         models::CalibrationReport* report, std::string* inputs);

}  // namespace rls::tools
