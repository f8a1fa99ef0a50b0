#include "tools/common/task_registry.h"

#include "tools/common/task.h"

namespace rls::tools {
namespace {

// The list: a new built-in task is one line here.
std::vector<const TaskDescriptor*>& tasks() {
  static std::vector<const TaskDescriptor*> list = {
      &kGridTask,
      &kMazeTask,
      &kFirstPersonTask,
      &kExternalTask,
  };
  return list;
}

}  // namespace

const std::vector<const TaskDescriptor*>& task_list() {
  return tasks();
}

std::string task_choices() {
  std::string text;
  for (const TaskDescriptor* task : tasks())
    text += (text.empty() ? "" : "|") + std::string(task->name);
  return text;
}

std::string task_names(bool (*pick)(const TaskDescriptor& task), const char* article) {
  std::vector<std::string> names;
  for (const TaskDescriptor* task : tasks()) {
    if (pick(*task)) names.push_back(article + std::string(task->name));
  }
  std::string text;
  for (size_t i = 0; i < names.size(); ++i)
    text += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return text;
}

std::string chosen_state_task_choices() {
  std::string text;
  for (const TaskDescriptor* task : tasks()) {
    if (task->states_can_be_chosen) text += (text.empty() ? "" : "|") + std::string(task->name);
  }
  return text;
}

const TaskDescriptor* find_task(const std::string& name) {
  for (const TaskDescriptor* task : tasks()) {
    if (name == task->name) return task;
  }
  return nullptr;
}

void register_task(const TaskDescriptor* task) {
  if (find_task(task->name) == nullptr) tasks().push_back(task);
}

Status TaskModel::place_state(int32_t i) {
  if (i < 0 || i >= state_count()) {
    return Status::Error(StatusCode::kOutOfRange, "task: state %d outside 0..%d", i,
                         state_count() - 1);
  }
  return environment().restore_state(state(i));
}

Status TaskModel::record(int32_t episodes, uint8_t* frames, int32_t* actions,
                         uint8_t* episode_starts, int32_t capacity, int32_t* count) {
  const Status status = record_teacher_episodes(environment(), *teacher(), episodes, frames,
                                                actions, capacity, count);
  if (!status.ok() || episode_starts == nullptr) return status;
  // The teacher is deterministic from the start: every episode is its route.
  const int32_t route = route_length();
  if (route < 1 || *count != episodes * route) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "demonstrations: %d pairs are not %d episodes of the %d-step route",
                         *count, episodes, route);
  }
  for (int32_t i = 0; i < *count; ++i)
    episode_starts[i] = i % route == 0 ? 1 : 0;
  return Status::Ok();
}

Status scratch_route_length(const TaskChoice& choice, int32_t* length) {
  auto task = std::make_unique<Task>();
  RLS_RETURN_IF_ERROR(task->create(choice));
  Plan plan;
  task->plan(plan);
  RLS_RETURN_IF_ERROR(plan.status());
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  RLS_RETURN_IF_ERROR(task->bind(arena));
  *length = task->route_length();
  return Status::Ok();
}

TaskArguments no_task_arguments(const TaskChoice&) {
  return {};
}

std::string no_task_identity(const TaskChoice&) {
  return "";
}

}  // namespace rls::tools
