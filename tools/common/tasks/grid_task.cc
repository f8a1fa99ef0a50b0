// The paper's task: an N x N grid seen from above (env/grid_nav.h), the staircase teacher.
#include <memory>
#include <string>

#include "tools/common/task.h"
#include "tools/common/tasks/builtin_tasks.h"

namespace rls::tools {

Status GridTaskModel::create(const TaskChoice& choice) {
  RLS_RETURN_IF_ERROR(GridNav::create(choice.grid, &grid_));
  teacher_ = GridTeacher(grid_);
  return Status::Ok();
}

namespace {

std::vector<FlagSpec> grid_flags() {
  return {{"grid", "N", "grid size N of --task grid (2..1000; default 5)"}};
}

bool read_grid(const Flags& flags, TaskChoice* choice) {
  for (const char* flag : {"env-cmd", "env-timeout", "env-hello"}) {
    if (flags.has(flag)) return flags.error(flag, "is for --task external, not grid");
  }
  for (const char* flag : {"map", "map-crc32", "views-crc32", "wall-tags"}) {
    if (flags.has(flag)) return flags.error(flag, "is for --task maze|first-person, not grid");
  }
  int64_t size = 0;
  if (!flags.integer("grid", GridConfig::kMinSize, GridConfig::kMaxSize, 5, &size)) return false;
  choice->grid = GridConfig::paper(static_cast<int32_t>(size));
  return true;
}

std::unique_ptr<TaskModel> make_grid() {
  return std::make_unique<GridTaskModel>();
}

std::string sides(const TaskChoice& choice) {
  return std::to_string(choice.grid.size) + "x" + std::to_string(choice.grid.size);
}

std::string grid_description(const TaskChoice& choice) {
  return "grid " + sides(choice);
}

// The grid's summary and files keep the fields they had before other tasks existed.
std::string grid_summary(const TaskChoice& choice, bool) {
  return "  \"grid\": " + std::to_string(choice.grid.size) + ",\n";
}

TaskArguments grid_metadata(const TaskChoice& choice) {
  return {{"grid", std::to_string(choice.grid.size)}};
}

std::string grid_states(const TaskChoice& choice) {
  return sides(choice) + " grid";
}

TaskRunNames grid_experiment(const TaskChoice& choice) {
  return {{"--grid", std::to_string(choice.grid.size)}, "grid", "", ""};
}

// The route is the grid's geometry: no search, and no frame cache (1000x1000 would be gigabytes).
Status grid_route_length(const TaskChoice& choice, int32_t* length) {
  GridNav grid;
  RLS_RETURN_IF_ERROR(GridNav::create(choice.grid, &grid));
  *length = grid.shortest_route_length();
  return Status::Ok();
}

// Render draws the grid from --grid on its own path; the firmware draws its cells' digits.
const TaskPicture kGridPicture = {nullptr, false, nullptr, FirmwareFrames::kGridDigits};

}  // namespace

const TaskDescriptor kGridTask = {
    "grid",
    0,
    grid_flags,
    read_grid,
    make_grid,
    grid_description,
    no_task_arguments,
    no_task_identity,
    grid_summary,
    grid_metadata,
    sides,
    grid_states,
    "cell",
    grid_experiment,
    grid_route_length,
    true,   // states_can_be_chosen
    false,  // single_environment
    &kGridPicture,
};

}  // namespace rls::tools
