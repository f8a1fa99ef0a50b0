// The task a command runs: `--task NAME` picks one of the registry's descriptors
// (tools/common/task_registry.h; grid, maze, first-person, external, with `--grid N`, `--map
// FILE|NAME` or `--env-cmd`), TaskChoice holds what its flags chose, and Task makes it through the
// descriptor's TaskModel: it plans and binds its memory (frame caches, the teacher's search) and
// answers what the commands ask of any task: its environment, its distinct states (the replay's
// frame slots, int8 calibration, eval's every-state pass) and its teacher's demonstrations. Host
// code: maps are read from files before startup.
#pragma once

#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "env/first_person_maze.h"
#include "env/first_person_teacher.h"
#include "env/grid_nav.h"
#include "env/maze.h"
#include "env/maze_teacher.h"
#include "env/nav_map.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/status.h"
#include "tools/common/external_task.h"
#include "tools/common/flags.h"
#include "tools/common/task_registry.h"

namespace rls::tools {

// The descriptors of the built-in tasks (tools/common/tasks/).
extern const TaskDescriptor kGridTask;
extern const TaskDescriptor kMazeTask;
extern const TaskDescriptor kFirstPersonTask;
extern const TaskDescriptor kExternalTask;

// What --task, --grid and --map chose, the map read and checked.
struct TaskChoice {
  const TaskDescriptor* task = &kGridTask;  // --task
  GridConfig grid;                          // the grid task's (--grid N)
  NavMap map;                               // the maze's and the first-person task's
  bool wall_tags = true;                    // the first-person task's --wall-tags
  // --map as a run records it: a built-in map's name, or the file's absolute path; empty for the
  // grid. map_crc32 is the CRC32 of the map's text.
  std::string map_source;
  uint32_t map_crc32 = 0;
  // The CRC32 of every state's frame in Task::state order, as this build draws them (maze and
  // first-person): what a run recorded must match, so a run never continues, and an experiment
  // never reuses a run, across a change of how the task is drawn. `recorded` says whether the
  // flags gave it (a run's args do).
  uint32_t views_crc32 = 0;
  bool views_crc32_recorded = false;
  ExternalChoice external;       // --task external's program (tools/common/external_task.h)
  std::vector<int64_t> numbers;  // what a registered task beyond the built-in ones read
};

// --task and every task's flags (--grid, --map, --wall-tags, --env-cmd, --env-timeout, and
// --map-crc32, --env-hello and --views-crc32, the CRCs a run's args record, which --resume checks).
std::vector<FlagSpec> task_flag_specs();
// The built-in maps, one "  NAME  description" line each, for --help.
std::string builtin_map_help();

// Fills *choice from parsed flags (the grid of --grid, or the map of --map, read and parsed);
// false after printing one line naming the flag, the file and place, and the problem.
bool read_task_choice(const Flags& flags, TaskChoice* choice);

// Reads a map from a built-in name or a file; false with one line ("FILE:LINE:COLUMN: problem")
// in *error. *source gets the name or the absolute path, *crc32 the text's CRC32.
bool load_map(const std::string& given, NavMap* map, std::string* source, uint32_t* crc32,
              std::string* error);

// The flags a run records for its task beyond those given: the map's source, its CRC32 and the
// views' CRC32.
std::vector<std::pair<std::string, std::string>> task_arguments(const TaskChoice& choice);

// "grid 15x15", "maze rooms5 (11x11)", "first-person my.map (9x7)".
std::string task_description(const TaskChoice& choice);

// The maze's and the first-person task's --map, --wall-tags, --map-crc32 and --views-crc32
// (tools/common/tasks/map_task.cc), read into *choice for the task choice->task names.
bool read_map_choice(const Flags& flags, TaskChoice* choice);

class Task {
 public:
  // Makes the chosen task at its start; no memory is taken yet.
  Status create(const TaskChoice& choice);

  // The blocks bind() carves: the grid's frame cache, the first-person view cache, the teachers'
  // distance tables.
  void plan(Plan& plan) const { model_->plan(plan); }
  // Carves them, renders every view and runs the teacher's search (startup work).
  Status bind(Arena& arena) { return model_->bind(arena); }

  Environment& environment() { return model_->environment(); }
  const Environment& environment() const { return model_->environment(); }
  int action_count() const { return model_->action_count(); }
  // The task's distinct states and the i-th of them as an Environment state id (restore_state).
  int32_t state_count() const { return model_->state_count(); }
  int64_t state(int32_t i) const;
  // Puts the environment in state(i).
  Status place_state(int32_t i) { return model_->place_state(i); }
  // The teacher's route from the start (bound teachers: after bind()).
  int32_t route_length() const { return model_->route_length(); }
  // The teacher's action in the current state (kTeacherAtGoal at the goal).
  int teacher_action() const { return model_->teacher_action(); }
  // `episodes` teacher episodes from the start as (frame, action) pairs; see
  // env/teacher_policy.h. episode_starts (optional, `capacity` bytes) gets 1 at each episode's
  // first pair and 0 elsewhere. Needs bind().
  Status collect_demonstrations(int32_t episodes, uint8_t* frames, int32_t* actions,
                                uint8_t* episode_starts, int32_t capacity, int32_t* count) {
    return model_->record(episodes, frames, actions, episode_starts, capacity, count);
  }

  // The external program's first failure (Ok for the built-in tasks, which cannot fail), and the
  // flag it raises so that the epoch under way stops at its next step.
  Status fault() const { return model_->fault(); }
  void set_stop_flag(volatile std::sig_atomic_t* flag) { model_->set_stop_flag(flag); }
  // Whether a checkpoint taken mid-episode can put the task back where it was (an external
  // program without save/restore restarts the episode in flight instead).
  bool restores_state() const { return model_->restores_state(); }

  const TaskChoice& choice() const { return choice_; }
  // The built-in tasks' environments, for their descriptors' pictures and searches
  // (tools/common/tasks/; the descriptor says which one this is).
  const GridNav& grid() const;
  const Maze& maze() const;
  const FirstPersonMaze& first_person() const;

 private:
  TaskChoice choice_;
  // Owned and const-callable: a Task's const questions (the teacher's action, the states) may ask
  // an external program, whose pipe is state the caller does not see.
  std::unique_ptr<TaskModel> model_;
};

// The teacher's route length on the chosen task, searched in a scratch arena of its own (for
// sizing P's demonstrations before the run's plan exists).
Status teacher_route_length(const TaskChoice& choice, int32_t* length);

}  // namespace rls::tools
