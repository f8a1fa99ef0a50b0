// The task registry: every task the command line reaches is one TaskDescriptor, a table of what a
// command asks of a task before it exists (its name and flags, reading them, how runs, summaries
// and exported files name it, its picture) and a TaskModel factory, the task made: its
// environment, states and teacher. tools/common and the commands loop over task_list() instead of
// switching on a kind, so a new task is one file that defines its descriptor and one line in the
// list (task_registry.cc), or for a test's task one register_task() call. Host code: descriptors
// are read at startup.
#pragma once

#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "env/teacher_policy.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/status.h"
#include "tools/common/flags.h"

namespace rls::tools {

struct TaskChoice;
class Task;         // tools/common/task.h
struct SheetImage;  // tools/common/first_person_sheet.h
using TaskArguments = std::vector<std::pair<std::string, std::string>>;

// How an experiment names the task: the flags each of its runs is given, and its manifest's and
// job's task, map and CRC32 (hex). The grid leaves the last two empty: its manifest and job keep
// its size, as before other tasks existed.
struct TaskRunNames {
  std::vector<std::string> flags;
  std::string task;
  std::string map;
  std::string crc32;
};

// A task made from its choice. create() takes no memory; plan() and bind() are the fixed-memory
// startup (caches, the teacher's search); everything after allocates nothing.
class TaskModel {
 public:
  virtual ~TaskModel() = default;
  virtual Status create(const TaskChoice& choice) = 0;
  virtual void plan(Plan& plan) const = 0;
  virtual Status bind(Arena& arena) = 0;

  virtual Environment& environment() = 0;
  // Known before bind() (an external program's from its hello).
  virtual int action_count() { return environment().action_count(); }
  // The distinct states (0: not known) and the i-th as an Environment state id, i in range.
  virtual int32_t state_count() const = 0;
  virtual int64_t state(int32_t i) const = 0;
  // Puts the environment in state(i); the default checks i and restores the state.
  virtual Status place_state(int32_t i);

  // The shared teacher interface (env/teacher_policy.h); null for a task whose teacher is asked
  // elsewhere (an external program's), which then overrides the three below.
  virtual const TeacherPolicy* teacher() const = 0;
  virtual int32_t route_length() const { return teacher()->route_length(); }
  virtual int teacher_action() { return teacher()->action_at(environment().save_state()); }
  // The teacher's episodes through the one recorder, record_teacher_episodes; episode_starts
  // (optional) gets 1 at each route's first pair.
  virtual Status record(int32_t episodes, uint8_t* frames, int32_t* actions,
                        uint8_t* episode_starts, int32_t capacity, int32_t* count);

  // A program's first failure and the flag that stops an epoch at its next step; the built-in
  // tasks cannot fail.
  virtual Status fault() const { return Status::Ok(); }
  virtual void set_stop_flag(volatile std::sig_atomic_t*) {}
  virtual bool restores_state() const { return true; }
};

// How the firmware (tools/firmware) draws a task's frames on the device, which decides the layout
// of the table it checks itself against: each grid cell's digit (the table lists every cell), or
// the raycaster on the map the table carries (the table is a walk). The device draws nothing else.
enum class FirmwareFrames { kNone, kGridDigits, kMapRaycast };

// A task as rlshape draws it itself: render's views and sheet of a task on a map (choice.map's
// cells), and the firmware's frames. The grid leaves the first three unset: render draws it from
// --grid on a path of its own (its digit canvas, its sheet's size limit).
struct TaskPicture {
  // render --cell K: the Environment state of the map's cell K (1.., (y + 1) + x * H) with the
  // agent facing `heading` (kHeadingNorth..kHeadingWest), which only a task with headings reads.
  int64_t (*cell_state)(int32_t cell, int32_t heading);
  // Whether the agent faces a way: render takes --heading for it and its view's line names it.
  bool headings;
  // render --sheet: the whole task (created, not bound) as one RGB picture, and what render says
  // of it after "wrote FILE: ", whole lines.
  Status (*sheet)(const TaskChoice& choice, const Task& task, SheetImage* sheet,
                  std::string* lines);
  FirmwareFrames firmware;
};

// The task's own part of the tools' texts and checks. Every pointer is set, except where said.
struct TaskDescriptor {
  const char* name;  // --task NAME
  // The "task" field of a run's checkpoint (0: none, so the grid's checkpoints keep their fields).
  int checkpoint_id;
  // Its flags for --help, in order; tasks that share a flag give the same spec (shown once).
  std::vector<FlagSpec> (*flags)();
  // Fills the choice from the flags once --task chose it: false after one line naming the flag.
  bool (*read)(const Flags& flags, TaskChoice* choice);
  std::unique_ptr<TaskModel> (*make)();
  // "grid 15x15", "maze rooms5 (11x11)".
  std::string (*description)(const TaskChoice& choice);
  // The flags a run records beyond those given (the map's source and CRCs).
  TaskArguments (*arguments)(const TaskChoice& choice);
  // Appended to a run's identity after "grid=N" ("" keeps the grid's identity as it was).
  std::string (*identity)(const TaskChoice& choice);
  // Its fields of a run's summary.json, each "  \"key\": value,\n".
  std::string (*summary)(const TaskChoice& choice, bool episode_restarted);
  // Its metadata of an exported safetensors file.
  TaskArguments (*metadata)(const TaskChoice& choice);
  // How eval's report names the task ("5x5", "the maze rooms3 (7x7)"), and how int8
  // calibration names the whole of its states ("5x5 grid", "maze rooms3 (7x7)").
  std::string (*where)(const TaskChoice& choice);
  std::string (*states)(const TaskChoice& choice);
  // What eval --dump-q calls a state ("cell", "state").
  const char* state_label;
  TaskRunNames (*experiment)(const TaskChoice& choice);
  // The teacher's route length on the chosen task without the run's plan (to size P's
  // demonstrations), searched in a scratch arena of its own.
  Status (*route_length)(const TaskChoice& choice, int32_t* length);
  // Whether its states can be chosen one by one (TaskModel::place_state): eval's --dump-q and
  // --reference, aliasing and int8 calibration at one frame visit every state. An external
  // program's cannot be: calibration then walks it (the teacher's route and a random walk), and
  // what visits every state refuses it in one line naming the task.
  bool states_can_be_chosen = true;
  // Whether it is one environment only (an external program is one process): --algo a3c, which
  // makes one per learner, refuses it.
  bool single_environment = false;
  // Its picture (render, the firmware's table); null for a task rlshape does not draw (an external
  // program's frames are the program's), which render and the firmware's table refuse by name.
  const TaskPicture* picture = nullptr;
  // Why the choice has no teacher to record demonstrations of ("" when it has one), naming the
  // task: record refuses it. Null: every choice has one.
  std::string (*no_teacher)(const TaskChoice& choice) = nullptr;
};

// The built-in tasks in --task order, then any register_task() added.
const std::vector<const TaskDescriptor*>& task_list();
// "grid|maze|first-person|external".
std::string task_choices();
// The names of the tasks `pick` says yes to, each after `article`: "grid, maze and first-person",
// "the grid and the first-person" (render's and the firmware's refusals).
std::string task_names(bool (*pick)(const TaskDescriptor& task), const char* article = "");
// The same of the tasks whose states can be chosen ("grid|maze|first-person").
std::string chosen_state_task_choices();
// Null for an unknown name.
const TaskDescriptor* find_task(const std::string& name);
// Adds a task after the built-in ones (tests' own tasks; before the flags are read).
void register_task(const TaskDescriptor* task);

// What most descriptors share: the route length of a teacher bound in a scratch arena, a
// metadata list that names the task, and an empty identity or argument list.
Status scratch_route_length(const TaskChoice& choice, int32_t* length);
TaskArguments no_task_arguments(const TaskChoice& choice);
std::string no_task_identity(const TaskChoice& choice);

}  // namespace rls::tools
