#include "tools/common/task.h"

#include <sys/stat.h>

#include <memory>

#include "env/builtin_maps.h"
#include "runtime/crc32.h"
#include "tools/common/files.h"
#include "tools/common/tasks/builtin_tasks.h"

namespace rls::tools {

std::vector<FlagSpec> task_flag_specs() {
  // Kept for the specs' lifetime; rebuilt only when a task was registered since.
  static std::string choices;
  if (choices != task_choices()) choices = task_choices();
  std::vector<FlagSpec> specs = {
      {"task", choices.c_str(),
       "the task: the paper's grid (default), the top-down maze, the first-person maze, or "
       "another program's (--env-cmd)"},
  };
  for (const TaskDescriptor* task : task_list()) {
    for (const FlagSpec& spec : task->flags()) {
      bool known = false;
      for (const FlagSpec& given : specs)
        known = known || std::string(given.name) == spec.name;
      if (!known) specs.push_back(spec);
    }
  }
  return specs;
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

bool read_task_choice(const Flags& flags, TaskChoice* choice) {
  std::vector<std::string> names;
  for (const TaskDescriptor* task : task_list())
    names.push_back(task->name);
  std::string name;
  if (!flags.choice("task", names, "grid", &name)) return false;
  choice->task = find_task(name);
  return choice->task->read(flags, choice);
}

std::vector<std::pair<std::string, std::string>> task_arguments(const TaskChoice& choice) {
  return choice.task->arguments(choice);
}

std::string task_description(const TaskChoice& choice) {
  return choice.task->description(choice);
}

Status Task::create(const TaskChoice& choice) {
  choice_ = choice;
  model_ = choice.task->make();
  return model_->create(choice_);
}

int64_t Task::state(int32_t i) const {
  if (i < 0 || i >= state_count()) return 0;
  return model_->state(i);
}

// Only the built-in tasks' own descriptors ask (the descriptor says which model this is).
const GridNav& Task::grid() const {
  return static_cast<const GridTaskModel&>(*model_).grid();
}

const Maze& Task::maze() const {
  return static_cast<const MazeTaskModel&>(*model_).maze();
}

const FirstPersonMaze& Task::first_person() const {
  return static_cast<const FirstPersonTaskModel&>(*model_).first_person();
}

Status teacher_route_length(const TaskChoice& choice, int32_t* length) {
  return choice.task->route_length(choice, length);
}

}  // namespace rls::tools
