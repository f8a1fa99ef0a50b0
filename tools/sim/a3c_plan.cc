#include "tools/sim/a3c_plan.h"

#include "models/a3c.h"

namespace rls::tools::sim {

size_t a3c_task_bytes(const Task& task) {
  Plan plan;
  task.plan(plan);
  return (plan.total_bytes() + 63) / 64 * 64;
}

void plan_a3c_run(const models::A2cConfig& config, const Task& task, Plan& plan) {
  models::A3c::plan(config, plan);
  task.plan(plan);
  const size_t bytes = a3c_task_bytes(task);
  if (bytes > 0) plan.add_array("a3c.learner_tasks", static_cast<size_t>(config.actors), bytes);
}

Status bind_a3c_tasks(const TaskChoice& choice, int count, size_t task_bytes, Arena& arena,
                      A3cTasks* out) {
  if (count < 1 || count > models::kMaxA3cLearners) {
    return Status::Error(StatusCode::kOutOfRange, "a3c: %d learner tasks, allowed 1..%d", count,
                         models::kMaxA3cLearners);
  }
  uint8_t* block = nullptr;
  if (task_bytes > 0) {
    void* raw = nullptr;
    RLS_RETURN_IF_ERROR(
        arena.allocate("a3c.learner_tasks", static_cast<size_t>(count) * task_bytes, 64, &raw));
    block = static_cast<uint8_t*>(raw);
  }
  out->count = count;
  for (int i = 0; i < count; ++i) {
    out->tasks[i] = std::make_unique<Task>();
    RLS_RETURN_IF_ERROR(out->tasks[i]->create(choice));
    out->arenas[i] = Arena(block + static_cast<size_t>(i) * task_bytes, task_bytes);
    RLS_RETURN_IF_ERROR(out->tasks[i]->bind(out->arenas[i]));
  }
  return Status::Ok();
}

}  // namespace rls::tools::sim
