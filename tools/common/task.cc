#include "tools/common/task.h"

#include <sys/stat.h>

#include <memory>

#include "env/builtin_maps.h"
#include "env/demonstrations.h"
#include "env/teacher.h"
#include "runtime/crc32.h"
#include "runtime/demo_folder.h"
#include "tools/common/files.h"

namespace rls::sim {

const char* task_name(TaskKind kind) {
  switch (kind) {
    case TaskKind::kGrid:
      return "grid";
    case TaskKind::kMaze:
      return "maze";
    case TaskKind::kFirstPerson:
      return "first-person";
    case TaskKind::kExternal:
      return "external";
  }
  return "?";
}

std::vector<FlagSpec> task_flag_specs() {
  return {
      {"task", kTaskChoices,
       "the task: the paper's grid (default), the top-down maze, the first-person maze, or "
       "another program's (--env-cmd)"},
      {"grid", "N", "grid size N of --task grid (2..1000; default 5)"},
      {"map", "FILE|NAME",
       "the map of --task maze|first-person: a map file (# wall, . floor, G goal, S or ^ > v < "
       "the start) or a built-in map (below)"},
      {"wall-tags", "on|off",
       "first-person: a fiducial tag on every wall face (default on; off: plain walls, whose "
       "views repeat along corridors)"},
      {"map-crc32", "HEX", "CRC32 the map's text must have (a run's args record it)"},
      {"views-crc32", "HEX",
       "CRC32 every state's frame must have as this build draws them (a run's args record it)"},
      {"env-cmd", "\"PROGRAM ARGS\"",
       "--task external: the simulator to start, no shell: split at spaces, 'single quotes' "
       "keep spaces (docs/PROTOCOL.md)"},
      {"env-timeout", "S", "--task external: seconds one reply may take (default 10)"},
      {"env-hello", "TEXT", "the hello the program must give (a run's args record it)"},
  };
}

std::string builtin_map_help() {
  size_t count = 0;
  const BuiltinMap* maps = builtin_maps(&count);
  std::string text = "built-in maps (--map NAME; a file of the same name needs a path, ./NAME):\n";
  for (size_t i = 0; i < count; ++i) {
    const std::string name = maps[i].name;
    text += "  " + name + std::string(name.size() < 10 ? 10 - name.size() : 1, ' ') +
            maps[i].description + "\n";
  }
  return text;
}

namespace {

std::string builtin_map_names() {
  size_t count = 0;
  const BuiltinMap* maps = builtin_maps(&count);
  std::string names;
  for (size_t i = 0; i < count; ++i)
    names += (i == 0 ? "" : ", ") + std::string(maps[i].name);
  return names;
}

}  // namespace

bool load_map(const std::string& given, NavMap* map, std::string* source, uint32_t* crc32,
              std::string* error) {
  std::string text;
  std::string name = given;
  if (const BuiltinMap* builtin = find_builtin_map(given.c_str())) {
    text = builtin->text;
    *source = given;
  } else {
    struct stat info;
    if (::stat(given.c_str(), &info) != 0) {
      *error = given + ": no such file, and not a built-in map (" + builtin_map_names() + ")";
      return false;
    }
    if (!S_ISREG(info.st_mode)) {
      *error = given + ": not a regular file (a map is a text file)";
      return false;
    }
    // Checked before reading, so a device or a huge file is refused unread.
    if (static_cast<uint64_t>(info.st_size) > NavMap::kMaxTextBytes) {
      *error = given + ": " + std::to_string(info.st_size) +
               " bytes, more than a map file can be (" + std::to_string(NavMap::kMaxTextBytes) +
               ")";
      return false;
    }
    std::vector<uint8_t> bytes;
    if (!read_whole_file(given, &bytes, error)) return false;
    text.assign(bytes.begin(), bytes.end());
    *source = absolute_path(given);
  }
  MapTextPlace place;
  const Status status = parse_nav_map(text.data(), text.size(), map, &place);
  if (!status.ok()) {
    char line[Status::kMessageCapacity + 512];
    format_map_error(name.c_str(), place, status, line, sizeof line);
    *error = line;
    return false;
  }
  *crc32 = rls::crc32(text.data(), text.size());
  return true;
}

namespace {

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

}  // namespace

bool read_task_choice(const Flags& flags, TaskChoice* choice) {
  TaskChoice& c = *choice;
  std::string kind;
  if (!flags.choice("task", {"grid", "maze", "first-person", "external"}, "grid", &kind)) {
    return false;
  }
  c.kind = kind == "grid"           ? TaskKind::kGrid
           : kind == "maze"         ? TaskKind::kMaze
           : kind == "first-person" ? TaskKind::kFirstPerson
                                    : TaskKind::kExternal;
  if (c.kind == TaskKind::kExternal) {
    for (const char* flag : {"grid", "map", "map-crc32", "views-crc32", "wall-tags"}) {
      if (flags.has(flag)) return flags.error(flag, "is not for --task external (the program's)");
    }
    return read_external_choice(flags, &c.external);
  }
  for (const char* flag : {"env-cmd", "env-timeout", "env-hello"}) {
    if (flags.has(flag)) return flags.error(flag, "is for --task external, not " + kind);
  }
  if (c.kind == TaskKind::kGrid) {
    for (const char* flag : {"map", "map-crc32", "views-crc32", "wall-tags"}) {
      if (flags.has(flag)) return flags.error(flag, "is for --task maze|first-person, not grid");
    }
    int64_t size = 0;
    if (!flags.integer("grid", GridConfig::kMinSize, GridConfig::kMaxSize, 5, &size)) return false;
    c.grid = GridConfig::paper(static_cast<int32_t>(size));
    return true;
  }
  if (flags.has("grid")) {
    return flags.error(
        "grid", std::string("is the grid's size; --task ") + kind + " takes --map FILE|NAME");
  }
  if (!flags.has("map")) {
    return flags.error("task", kind + " needs --map FILE|NAME (a map file or a built-in map)");
  }
  if (c.kind != TaskKind::kFirstPerson && flags.has("wall-tags")) {
    return flags.error("wall-tags", "is for --task first-person, not " + kind);
  }
  if (!flags.on_off("wall-tags", true, &c.wall_tags)) return false;
  std::string error;
  if (!load_map(flags.text("map", ""), &c.map, &c.map_source, &c.map_crc32, &error)) {
    return flags.error("map", error);
  }
  if (flags.has("map-crc32")) {
    const std::string recorded = flags.text("map-crc32", "");
    if (recorded.size() != 8 ||
        recorded.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
      return flags.error("map-crc32", "'" + recorded + "' is not a CRC32 in hex (1a2b3c4d)");
    }
    const uint32_t expected = static_cast<uint32_t>(std::stoul(recorded, nullptr, 16));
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
      return flags.error("map", flags.text("map", "") + ": this build draws its " +
                                    task_name(c.kind) + " views with CRC32 " +
                                    crc32_text(c.views_crc32).text + ", the run was made with " +
                                    crc32_text(expected).text + " (the renderer changed since)");
    }
  }
  return true;
}

std::vector<std::pair<std::string, std::string>> task_arguments(const TaskChoice& choice) {
  if (choice.kind == TaskKind::kGrid) return {};
  if (choice.kind == TaskKind::kExternal) return {{"env-hello", hello_text(choice.external.hello)}};
  return {{"map", choice.map_source},
          {"map-crc32", crc32_text(choice.map_crc32).text},
          {"views-crc32", crc32_text(choice.views_crc32).text}};
}

std::string task_description(const TaskChoice& choice) {
  if (choice.kind == TaskKind::kGrid) {
    return "grid " + std::to_string(choice.grid.size) + "x" + std::to_string(choice.grid.size);
  }
  if (choice.kind == TaskKind::kExternal) {
    return "external '" + choice.external.command + "' (" +
           std::to_string(choice.external.hello.actions) + " actions)";
  }
  return std::string(task_name(choice.kind)) + " " + choice.map_source + " (" +
         std::to_string(choice.map.width) + "x" + std::to_string(choice.map.height) +
         (choice.wall_tags ? ")" : ", plain walls)");
}

Status Task::create(const TaskChoice& choice) {
  choice_ = choice;
  switch (choice.kind) {
    case TaskKind::kGrid:
      return GridNav::create(choice.grid, &grid_);
    case TaskKind::kMaze:
      return Maze::create(choice.map, &maze_);
    case TaskKind::kFirstPerson:
      return FirstPersonMaze::create(choice.map, choice.wall_tags, &first_person_);
    case TaskKind::kExternal:
      return Status::Ok();  // the program starts in bind()
  }
  return Status::Error(StatusCode::kInvalidArgument, "task: unknown kind");
}

void Task::plan(Plan& plan) const {
  switch (choice_.kind) {
    case TaskKind::kGrid:
      GridNav::plan_frame_cache(choice_.grid, plan);
      return;
    case TaskKind::kMaze:
      MazeTeacher::plan(maze_, plan);
      return;
    case TaskKind::kFirstPerson:
      FirstPersonMaze::plan_view_cache(choice_.map, plan);
      FirstPersonTeacher::plan(choice_.map, plan);
      return;
    case TaskKind::kExternal:
      ExternalEnvironment::plan(choice_.external.hello, plan);
      return;
  }
}

Status Task::bind(Arena& arena) {
  switch (choice_.kind) {
    case TaskKind::kGrid:
      return grid_.bind_frame_cache(arena);
    case TaskKind::kMaze:
      return maze_teacher_.bind(maze_, arena);
    case TaskKind::kFirstPerson:
      RLS_RETURN_IF_ERROR(first_person_.bind_view_cache(arena));
      return first_person_teacher_.bind(first_person_, arena);
    case TaskKind::kExternal: {
      RLS_RETURN_IF_ERROR(external_.bind(choice_.external.hello, arena));
      external_argv_.clear();
      for (std::string& arg : choice_.external.argv)
        external_argv_.push_back(arg.data());
      external_argv_.push_back(nullptr);
      const Status status = external_.start(external_argv_.data(), choice_.external.timeout_ms);
      if (status.ok()) return status;
      return Status::Error(status.code(), "%s: %s", short_program_label(choice_.external).c_str(),
                           status.message());
    }
  }
  return Status::Error(StatusCode::kInvalidArgument, "task: unknown kind");
}

Environment& Task::environment() {
  switch (choice_.kind) {
    case TaskKind::kGrid:
      return grid_;
    case TaskKind::kMaze:
      return maze_;
    case TaskKind::kExternal:
      return external_;
    case TaskKind::kFirstPerson:
      break;
  }
  return first_person_;
}

const Environment& Task::environment() const {
  return const_cast<Task*>(this)->environment();
}

int Task::action_count() const {
  // Known from the hello before the program runs for the task (bind).
  if (choice_.kind == TaskKind::kExternal) return static_cast<int>(choice_.external.hello.actions);
  return environment().action_count();
}

int32_t Task::state_count() const {
  switch (choice_.kind) {
    case TaskKind::kGrid:
      return grid_.cell_count();
    case TaskKind::kMaze:
      return maze_.free_cell_count();
    case TaskKind::kExternal:
      return static_cast<int32_t>(choice_.external.hello.states);  // 0: not known
    case TaskKind::kFirstPerson:
      break;
  }
  return first_person_.state_count();
}

int64_t Task::state(int32_t i) const {
  if (i < 0 || i >= state_count()) return 0;
  switch (choice_.kind) {
    case TaskKind::kGrid:
      return i + 1;
    case TaskKind::kMaze: {
      // The i-th floor cell by cell number.
      const NavMap& map = maze_.map();
      int32_t rank = 0;
      for (int32_t cell = 0; cell < map.cell_count(); ++cell) {
        if (map.walls[cell] != 0) continue;
        if (rank++ == i) return cell + 1;
      }
      return 0;
    }
    case TaskKind::kExternal:
      return 0;  // its states have no numbers rlshape knows (state_count() says 0 or the bound)
    case TaskKind::kFirstPerson:
      break;
  }
  return first_person_.state(i);
}

Status Task::place_state(int32_t i) {
  if (choice_.kind == TaskKind::kExternal) {
    return Status::Error(StatusCode::kUnimplemented,
                         "task: an external program cannot be put in a chosen state");
  }
  if (i < 0 || i >= state_count()) {
    return Status::Error(StatusCode::kOutOfRange, "task: state %d outside 0..%d", i,
                         state_count() - 1);
  }
  return environment().restore_state(state(i));
}

int32_t Task::route_length() const {
  switch (choice_.kind) {
    case TaskKind::kGrid:
      return grid_.shortest_route_length();
    case TaskKind::kMaze:
      return maze_teacher_.route_length();
    case TaskKind::kExternal:
      return static_cast<int32_t>(choice_.external.hello.teacher_steps);  // the longest episode
    case TaskKind::kFirstPerson:
      break;
  }
  return first_person_teacher_.route_length();
}

int Task::teacher_action() const {
  switch (choice_.kind) {
    case TaskKind::kGrid:
      return rls::teacher_action(grid_.x(), grid_.y(), choice_.grid.goal_x, choice_.grid.goal_y);
    case TaskKind::kMaze:
      return maze_teacher_.action(maze_.x(), maze_.y());
    case TaskKind::kExternal: {
      int action = -1;
      // A failure is kept in fault(); the caller sees -1, as at the goal.
      static_cast<void>(const_cast<ExternalEnvironment&>(external_).teacher_action(&action));
      return action;
    }
    case TaskKind::kFirstPerson:
      break;
  }
  return first_person_teacher_.action(first_person_.x(), first_person_.y(),
                                      first_person_.heading());
}

Status Task::collect_demonstrations(int32_t episodes, uint8_t* frames, int32_t* actions,
                                    uint8_t* episode_starts, int32_t capacity, int32_t* count) {
  Status status;
  switch (choice_.kind) {
    case TaskKind::kGrid:
      status = rls::collect_demonstrations(grid_, episodes, frames, actions, capacity, count);
      break;
    case TaskKind::kMaze:
      status = collect_maze_demonstrations(maze_, maze_teacher_, episodes, frames, actions,
                                           capacity, count);
      break;
    case TaskKind::kFirstPerson:
      status = record_teacher_episodes(first_person_, first_person_teacher_, episodes, frames,
                                       actions, capacity, count);
      break;
    case TaskKind::kExternal: {
      // Its episodes may differ in length: the recorder marks each start itself.
      const Status recorded = record_external_demonstrations(external_, episodes, frames, actions,
                                                             episode_starts, capacity, count);
      if (recorded.ok()) return recorded;
      return Status::Error(recorded.code(), "%s: %s", short_program_label(choice_.external).c_str(),
                           recorded.message());
    }
  }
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

Status Task::fault() const {
  if (choice_.kind != TaskKind::kExternal || external_.fault().ok()) return Status::Ok();
  return Status::Error(external_.fault().code(), "%s: %s",
                       short_program_label(choice_.external).c_str(), external_.fault().message());
}

bool Task::restores_state() const {
  return choice_.kind != TaskKind::kExternal || external_.restores_state();
}

Status teacher_route_length(const TaskChoice& choice, int32_t* length) {
  if (choice.kind == TaskKind::kExternal) {
    if (!choice.external.hello.has_teacher()) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "%s has no teacher (its hello says so): P needs demonstrations, give "
                           "--demos FOLDER (frames.npy, actions.npy) or --shaping off",
                           short_program_label(choice.external).c_str());
    }
    *length = static_cast<int32_t>(choice.external.hello.teacher_steps);
    return Status::Ok();
  }
  auto task = std::make_unique<Task>();
  RLS_RETURN_IF_ERROR(task->create(choice));
  if (choice.kind == TaskKind::kGrid) {
    *length = task->route_length();
    return Status::Ok();
  }
  // Only the teacher's table: the view cache is not needed to search.
  Plan plan;
  if (choice.kind == TaskKind::kMaze) {
    MazeTeacher::plan(task->maze(), plan);
  } else {
    FirstPersonTeacher::plan(choice.map, plan);
  }
  RLS_RETURN_IF_ERROR(plan.status());
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  if (choice.kind == TaskKind::kMaze) {
    MazeTeacher teacher;
    RLS_RETURN_IF_ERROR(teacher.bind(task->maze(), arena));
    *length = teacher.route_length();
  } else {
    FirstPersonTeacher teacher;
    RLS_RETURN_IF_ERROR(teacher.bind(task->first_person(), arena));
    *length = teacher.route_length();
  }
  return Status::Ok();
}

}  // namespace rls::sim
