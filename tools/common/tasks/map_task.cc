// The two tasks on a map (env/nav_map.h): the maze seen from above and the first-person maze. They
// share their flags (--map, --wall-tags and the CRCs a run records) and how runs name them.
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/crc32.h"
#include "runtime/host/demo_folder.h"
#include "tools/common/files.h"
#include "tools/common/first_person_sheet.h"
#include "tools/common/grid_sheet.h"
#include "tools/common/task.h"
#include "tools/common/tasks/builtin_tasks.h"

namespace rls::tools {

Status MazeTaskModel::create(const TaskChoice& choice) {
  return Maze::create(choice.map, &maze_);
}

int64_t MazeTaskModel::state(int32_t i) const {
  // The i-th floor cell by cell number.
  const NavMap& map = maze_.map();
  int32_t rank = 0;
  for (int32_t cell = 0; cell < map.cell_count(); ++cell) {
    if (map.walls[cell] != 0) continue;
    if (rank++ == i) return cell + 1;
  }
  return 0;
}

Status FirstPersonTaskModel::create(const TaskChoice& choice) {
  return FirstPersonMaze::create(choice.map, choice.wall_tags, &maze_);
}

void FirstPersonTaskModel::plan(Plan& plan) const {
  FirstPersonMaze::plan_view_cache(maze_.map(), plan);
  FirstPersonTeacher::plan(maze_.map(), plan);
}

Status FirstPersonTaskModel::bind(Arena& arena) {
  RLS_RETURN_IF_ERROR(maze_.bind_view_cache(arena));
  return teacher_.bind(maze_, arena);
}

namespace {

std::vector<FlagSpec> map_flags() {
  return {
      {"map", "FILE|NAME",
       "the map of --task maze|first-person: a map file (# wall, . floor, G goal, S or ^ > v < "
       "the start) or a built-in map (below)"},
      {"wall-tags", "on|off",
       "first-person: a fiducial tag on every wall face (default on; off: plain walls, whose "
       "views repeat along corridors)"},
      {"map-crc32", "HEX", "CRC32 the map's text must have (a run's args record it)"},
      {"views-crc32", "HEX",
       "CRC32 every state's frame must have as this build draws them (a run's args record it)"},
  };
}

std::unique_ptr<TaskModel> make_maze() {
  return std::make_unique<MazeTaskModel>();
}
std::unique_ptr<TaskModel> make_first_person() {
  return std::make_unique<FirstPersonTaskModel>();
}

std::string map_description(const TaskChoice& choice) {
  return std::string(choice.task->name) + " " + choice.map_source + " (" +
         std::to_string(choice.map.width) + "x" + std::to_string(choice.map.height) +
         (choice.wall_tags ? ")" : ", plain walls)");
}

TaskArguments map_arguments(const TaskChoice& choice) {
  return {{"map", choice.map_source},
          {"map-crc32", crc32_text(choice.map_crc32).text},
          {"views-crc32", crc32_text(choice.views_crc32).text}};
}

// By the map's content, not where it is.
std::string map_identity(const TaskChoice& choice) {
  return std::string(" task=") + choice.task->name + " map=" + crc32_text(choice.map_crc32).text +
         (choice.wall_tags ? "" : " tags=off") + " views=" +
         (choice.views_crc32_recorded ? crc32_text(choice.views_crc32).text : "unrecorded");
}

std::string map_summary(const TaskChoice& choice, bool) {
  std::string json = std::string("  \"task\": \"") + choice.task->name + "\",\n" + "  \"map\": \"" +
                     json_escape(choice.map_source) + "\",\n" + "  \"map_crc32\": \"" +
                     crc32_text(choice.map_crc32).text + "\",\n" + "  \"views_crc32\": \"" +
                     crc32_text(choice.views_crc32).text + "\",\n";
  if (choice.task == &kFirstPersonTask) {
    json += std::string("  \"wall_tags\": ") + (choice.wall_tags ? "true" : "false") + ",\n";
  }
  return json + "  \"map_size\": [" + std::to_string(choice.map.width) + ", " +
         std::to_string(choice.map.height) + "],\n";
}

TaskArguments map_metadata(const TaskChoice& choice) {
  return {{"task", choice.task->name},
          {"map", choice.map_source},
          {"map_crc32", crc32_text(choice.map_crc32).text}};
}

// Each run gets the map by its absolute path (or built-in name) and CRCs, so every seed trains on
// the same map from any directory.
TaskRunNames map_experiment(const TaskChoice& choice) {
  const std::string crc = crc32_text(choice.map_crc32).text;
  return {{"--task", choice.task->name, "--map", choice.map_source, "--map-crc32", crc,
           "--views-crc32", crc32_text(choice.views_crc32).text},
          choice.task->name,
          choice.map_source,
          crc};
}

std::string map_where(const TaskChoice& choice) {
  return "the " + task_description(choice);
}

// "1a2b3c4d" -> the value; false unless eight hex digits.
bool parse_crc32(const std::string& text, uint32_t* value) {
  if (text.size() != 8 || text.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
    return false;
  }
  *value = static_cast<uint32_t>(std::stoul(text, nullptr, 16));
  return true;
}

// Every state's frame, drawn without caches, in Task::state order.
Status views_crc32(const TaskChoice& choice, uint32_t* crc) {
  auto task = std::make_unique<Task>();
  RLS_RETURN_IF_ERROR(task->create(choice));
  std::vector<uint8_t> frame(kFrameBytes);
  uint32_t value = 0;
  for (int32_t i = 0; i < task->state_count(); ++i) {
    RLS_RETURN_IF_ERROR(task->place_state(i));
    task->environment().observe(frame.data());
    value = rls::crc32(frame.data(), frame.size(), value);
  }
  *crc = value;
  return Status::Ok();
}

// --map-crc32 against the map read, and --views-crc32 against its views as this build draws them.
bool check_recorded_crcs(const Flags& flags, TaskChoice* choice) {
  TaskChoice& c = *choice;
  if (flags.has("map-crc32")) {
    const std::string recorded = flags.text("map-crc32", "");
    uint32_t expected = 0;
    if (!parse_crc32(recorded, &expected)) {
      return flags.error("map-crc32", "'" + recorded + "' is not a CRC32 in hex (1a2b3c4d)");
    }
    if (expected != c.map_crc32) {
      return flags.error("map", flags.text("map", "") + ": its CRC32 is " +
                                    crc32_text(c.map_crc32).text + ", the run was made with " +
                                    crc32_text(expected).text + " (the map changed)");
    }
  }
  const Status drawn = views_crc32(c, &c.views_crc32);
  if (!drawn.ok()) return flags.error("map", flags.text("map", "") + ": " + drawn.message());
  c.views_crc32_recorded = flags.has("views-crc32");
  if (c.views_crc32_recorded) {
    const std::string recorded = flags.text("views-crc32", "");
    uint32_t expected = 0;
    if (!parse_crc32(recorded, &expected)) {
      return flags.error("views-crc32", "'" + recorded + "' is not a CRC32 in hex (1a2b3c4d)");
    }
    if (expected != c.views_crc32) {
      return flags.error("map", flags.text("map", "") + ": this build draws its " + c.task->name +
                                    " views with CRC32 " + crc32_text(c.views_crc32).text +
                                    ", the run was made with " + crc32_text(expected).text +
                                    " (the renderer changed since)");
    }
  }
  return true;
}

// Only the teacher's table: the view cache is not needed to search.
template <typename Teacher>
Status teacher_only_route_length(const TaskChoice& choice, int32_t* length) {
  auto task = std::make_unique<Task>();
  RLS_RETURN_IF_ERROR(task->create(choice));
  Plan plan;
  if constexpr (std::is_same_v<Teacher, MazeTeacher>) {
    MazeTeacher::plan(task->maze(), plan);
  } else {
    FirstPersonTeacher::plan(choice.map, plan);
  }
  RLS_RETURN_IF_ERROR(plan.status());
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  Teacher teacher;
  if constexpr (std::is_same_v<Teacher, MazeTeacher>) {
    RLS_RETURN_IF_ERROR(teacher.bind(task->maze(), arena));
  } else {
    RLS_RETURN_IF_ERROR(teacher.bind(task->first_person(), arena));
  }
  *length = teacher.route_length();
  return Status::Ok();
}

// render --cell K: the maze's state is its cell number; the first-person maze's is the cell
// facing a way.
int64_t maze_cell_state(int32_t cell, int32_t) {
  return cell;
}
int64_t first_person_cell_state(int32_t cell, int32_t heading) {
  return FirstPersonMaze::state_of_cell(cell - 1, heading);
}

// The top-down maze's sheet: every cell's view, start and goal marked.
Status maze_sheet(const TaskChoice& choice, const Task& task, SheetImage* sheet,
                  std::string* lines) {
  RLS_RETURN_IF_ERROR(render_maze_sheet(task.maze(), &sheet->rgb, &sheet->width, &sheet->height));
  *lines = "the " + task_description(choice) +
           ", every cell's 84x84 view, start green, goal red, " + std::to_string(sheet->width) +
           "x" + std::to_string(sheet->height) + " RGB\n";
  return Status::Ok();
}

// The first-person sheet: the map with the teacher's route beside every view, and how many
// states share their view.
Status first_person_sheet(const TaskChoice& choice, const Task& task, SheetImage* sheet,
                          std::string* lines) {
  // The teacher's route needs its search: a scratch arena of exactly its plan.
  Plan plan;
  FirstPersonTeacher::plan(choice.map, plan);
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  FirstPersonTeacher teacher;
  RLS_RETURN_IF_ERROR(teacher.bind(task.first_person(), arena));
  RLS_RETURN_IF_ERROR(render_first_person_sheet(task.first_person(), teacher, sheet));
  ViewAliasing aliasing;
  RLS_RETURN_IF_ERROR(measure_view_aliasing(task.first_person(), teacher, &aliasing));
  *lines = "the " + task_description(choice) + ", " +
           std::to_string(task.first_person().state_count()) +
           " views (4 a floor cell), teacher's route of " + std::to_string(teacher.route_length()) +
           " actions, " + std::to_string(sheet->width) + "x" + std::to_string(sheet->height) +
           " RGB\nviews: " + std::to_string(aliasing.distinct) + " distinct of " +
           std::to_string(aliasing.states) + " states; " + std::to_string(aliasing.shared) +
           " states share their view with another, " + std::to_string(aliasing.conflicting) +
           " of them with one where the teacher acts otherwise\n";
  return Status::Ok();
}

// The firmware draws no top-down maze; it raycasts the first-person maze from the table's map.
const TaskPicture kMazePicture = {maze_cell_state, false, maze_sheet, FirmwareFrames::kNone};
const TaskPicture kFirstPersonPicture = {first_person_cell_state, true, first_person_sheet,
                                         FirmwareFrames::kMapRaycast};

}  // namespace

bool read_map_choice(const Flags& flags, TaskChoice* choice) {
  TaskChoice& c = *choice;
  const std::string kind = c.task->name;
  for (const char* flag : {"env-cmd", "env-timeout", "env-hello"}) {
    if (flags.has(flag)) return flags.error(flag, "is for --task external, not " + kind);
  }
  if (flags.has("grid")) {
    return flags.error("grid", "is the grid's size; --task " + kind + " takes --map FILE|NAME");
  }
  if (!flags.has("map")) {
    return flags.error("task", kind + " needs --map FILE|NAME (a map file or a built-in map)");
  }
  if (c.task != &kFirstPersonTask && flags.has("wall-tags")) {
    return flags.error("wall-tags", "is for --task first-person, not " + kind);
  }
  if (!flags.on_off("wall-tags", true, &c.wall_tags)) return false;
  std::string error;
  if (!load_map(flags.text("map", ""), &c.map, &c.map_source, &c.map_crc32, &error)) {
    return flags.error("map", error);
  }
  return check_recorded_crcs(flags, choice);
}

const TaskDescriptor kMazeTask = {
    "maze",
    1,
    map_flags,
    read_map_choice,
    make_maze,
    map_description,
    map_arguments,
    map_identity,
    map_summary,
    map_metadata,
    map_where,
    task_description,
    "cell",
    map_experiment,
    teacher_only_route_length<MazeTeacher>,
    true,   // states_can_be_chosen
    false,  // single_environment
    &kMazePicture,
};

const TaskDescriptor kFirstPersonTask = {
    "first-person",
    2,
    map_flags,
    read_map_choice,
    make_first_person,
    map_description,
    map_arguments,
    map_identity,
    map_summary,
    map_metadata,
    map_where,
    task_description,
    "state",
    map_experiment,
    teacher_only_route_length<FirstPersonTeacher>,
    true,   // states_can_be_chosen
    false,  // single_environment
    &kFirstPersonPicture,
};

}  // namespace rls::tools
