// The memory of an --algo a3c run in one plan: the learner's blocks (models/a3c.h), the task the
// demonstrations and test sessions use, then one block holding a task per learner. Each of those
// is the task's own plan, bound into an arena over its slice, so the learners step environments
// of their own and the plan does not grow by a task's blocks per learner.
#pragma once

#include <cstddef>
#include <memory>

#include "models/a2c.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/status.h"
#include "tools/common/task.h"

namespace rls::tools::sim {

// One learner's task: its plan's total rounded up to whole 64-byte lines.
size_t a3c_task_bytes(const Task& task);
void plan_a3c_run(const models::A2cConfig& config, const Task& task, Plan& plan);

// The learners' tasks: `count` made from `choice` and bound into slices of one block carved from
// `arena` (after the learner and the main task, as planned).
struct A3cTasks {
  std::unique_ptr<Task> tasks[64];
  Arena arenas[64];
  int count = 0;
};
Status bind_a3c_tasks(const TaskChoice& choice, int count, size_t task_bytes, Arena& arena,
                      A3cTasks* out);

}  // namespace rls::tools::sim
