#include "tools/common/task_stacks.h"

#include <algorithm>
#include <memory>

#include "models/export/rlsw_writer.h"
#include "models/layer_table.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "tools/common/task_calibration.h"

namespace rls::tools {
namespace {

void record(Task& task, bool episode_start, TaskWalk* walk) {
  const size_t at = walk->frames.size();
  walk->frames.resize(at + kFrameBytes);
  task.environment().observe(walk->frames.data() + at);
  walk->episode_start.push_back(episode_start ? 1 : 0);
  walk->states.push_back(task.environment().state_id());
}

}  // namespace

Status walk_task(Task& task, int random_steps, uint64_t seed, TaskWalk* out) {
  if (out == nullptr || random_steps < 0) {
    return Status::Error(StatusCode::kInvalidArgument, "walk: %d random steps (>= 0), non-null",
                         random_steps);
  }
  *out = TaskWalk();
  Environment& env = task.environment();
  env.reset();
  const int32_t route = task.route_length();
  for (int32_t i = 0; i < route; ++i) {
    const int action = task.teacher_action();
    if (action < 0) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "walk: the teacher has no action at step %d of its %d-step route", i,
                           route);
    }
    record(task, i == 0, out);
    env.step(action);
  }
  out->route_steps = out->steps();
  // A stream of its own: the walk is the same whatever else draws from the seed.
  Rng rng(seed, 0x77616c6bu);
  const uint32_t actions = static_cast<uint32_t>(env.action_count());
  env.reset();
  bool start = true;
  for (int i = 0; i < random_steps; ++i) {
    record(task, start, out);
    start = env.step(static_cast<int>(rng.uniform_below(actions))).terminal;
    if (start) env.reset();
  }
  return Status::Ok();
}

void walk_stack(const TaskWalk& walk, int history, int step, uint8_t* out) {
  // The frames of the history, oldest first: before the episode's first step, that step's frame.
  int first = step;
  while (first > 0 && walk.episode_start[static_cast<size_t>(first)] == 0)
    --first;
  for (int c = 0; c < history; ++c) {
    const int s = std::max(first, step - (history - 1) + c);
    const uint8_t* frame = walk.frames.data() + static_cast<size_t>(s) * kFrameBytes;
    for (int p = 0; p < kFrameBytes; ++p)
      out[static_cast<size_t>(p) * history + c] = frame[p];
  }
}

void walk_stacks(const TaskWalk& walk, int history, std::vector<uint8_t>* inputs) {
  const size_t bytes = static_cast<size_t>(models::layers::input_count(history));
  inputs->assign(bytes * static_cast<size_t>(walk.steps()), 0);
  for (int s = 0; s < walk.steps(); ++s)
    walk_stack(walk, history, s, inputs->data() + bytes * static_cast<size_t>(s));
}

Status walk_task_choice(const TaskChoice& choice, int random_steps, uint64_t seed, TaskWalk* out) {
  auto task = std::make_unique<Task>();
  RLS_RETURN_IF_ERROR(task->create(choice));
  Plan plan;
  task->plan(plan);
  RLS_RETURN_IF_ERROR(plan.status());
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  void* base = region.data() + (64 - reinterpret_cast<uintptr_t>(region.data()) % 64) % 64;
  Arena arena(base, plan.total_bytes());
  RLS_RETURN_IF_ERROR(task->bind(arena));
  const Status status = walk_task(*task, random_steps, seed, out);
  // An external program's failure first: it is why a walk through it went wrong.
  RLS_RETURN_IF_ERROR(task->fault());
  return status;
}

Status build_rlsw_calibrated_for_history(const float* parameters, int actions, int history,
                                         const TaskChoice& task, int64_t wanted,
                                         std::vector<uint8_t>* out,
                                         models::CalibrationReport* report, std::string* inputs) {
  if (report == nullptr || inputs == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "calibrated export: null report");
  }
  const bool walked = history > 1 || !task.task->states_can_be_chosen;
  if (!walked) {
    int states = 0;
    int total = 0;
    RLS_RETURN_IF_ERROR(build_rlsw_calibrated_on_task(parameters, actions, task, wanted, out,
                                                      report, &states, &total));
    *inputs = std::to_string(states) + " of " + std::to_string(total) + " states";
    return Status::Ok();
  }
  int64_t steps = wanted;
  if (steps == 0) {
    auto sizing = std::make_unique<Task>();
    RLS_RETURN_IF_ERROR(sizing->create(task));
    // An external program may not say how many states it has: then the most calibration takes.
    const int64_t states = sizing->state_count();
    steps = states > 0 ? std::min<int64_t>(states, kMaxCalibrationStates) : kMaxCalibrationStates;
  }
  TaskWalk walk;
  RLS_RETURN_IF_ERROR(walk_task_choice(task, static_cast<int>(steps), kRandomWalkSeed, &walk));
  std::vector<uint8_t> stacks;
  walk_stacks(walk, history, &stacks);
  models::CalibratedInt8 calibrated;
  RLS_RETURN_IF_ERROR(models::calibrate_int8(parameters, actions, history, stacks.data(),
                                             walk.steps(), &calibrated));
  RLS_RETURN_IF_ERROR(models::build_rlsw_calibrated(parameters, actions, calibrated, out));
  *report = calibrated.report;
  const std::string what =
      history > 1 ? " stacks of " + std::to_string(history) + " frames" : " frames of the walks";
  *inputs = std::to_string(walk.steps()) + what + ": the teacher's route (" +
            std::to_string(walk.route_steps) + ") and a random walk (" +
            std::to_string(walk.steps() - walk.route_steps) + ")";
  return Status::Ok();
}

}  // namespace rls::tools
