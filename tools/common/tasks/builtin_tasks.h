// The TaskModels of the built-in tasks, declared for what reaches into a built-in task's own
// environment (Task::grid(), maze(), first_person(): the pictures that only these tasks draw).
// Each is defined with its descriptor in this folder.
#pragma once

#include <string>
#include <vector>

#include "env/external_environment.h"
#include "env/first_person_maze.h"
#include "env/first_person_teacher.h"
#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "env/maze.h"
#include "env/maze_teacher.h"
#include "tools/common/external_task.h"
#include "tools/common/task_registry.h"

namespace rls::tools {

class GridTaskModel final : public TaskModel {
 public:
  Status create(const TaskChoice& choice) override;
  void plan(Plan& plan) const override { GridNav::plan_frame_cache(grid_.config(), plan); }
  Status bind(Arena& arena) override { return grid_.bind_frame_cache(arena); }
  Environment& environment() override { return grid_; }
  int32_t state_count() const override { return grid_.cell_count(); }
  int64_t state(int32_t i) const override { return i + 1; }
  const TeacherPolicy* teacher() const override { return &teacher_; }
  const GridNav& grid() const { return grid_; }

 private:
  GridNav grid_;
  GridTeacher teacher_{grid_};
};

class MazeTaskModel final : public TaskModel {
 public:
  Status create(const TaskChoice& choice) override;
  void plan(Plan& plan) const override { MazeTeacher::plan(maze_, plan); }
  Status bind(Arena& arena) override { return teacher_.bind(maze_, arena); }
  Environment& environment() override { return maze_; }
  int32_t state_count() const override { return maze_.free_cell_count(); }
  int64_t state(int32_t i) const override;
  const TeacherPolicy* teacher() const override { return &teacher_; }
  const Maze& maze() const { return maze_; }

 private:
  Maze maze_;
  MazeTeacher teacher_;
};

class FirstPersonTaskModel final : public TaskModel {
 public:
  Status create(const TaskChoice& choice) override;
  void plan(Plan& plan) const override;
  Status bind(Arena& arena) override;
  Environment& environment() override { return maze_; }
  int32_t state_count() const override { return maze_.state_count(); }
  int64_t state(int32_t i) const override { return maze_.state(i); }
  const TeacherPolicy* teacher() const override { return &teacher_; }
  const FirstPersonMaze& first_person() const { return maze_; }

 private:
  FirstPersonMaze maze_;
  FirstPersonTeacher teacher_;
};

// Another program's task: its teacher, states and faults are the program's, asked over the pipe.
class ExternalTaskModel final : public TaskModel {
 public:
  Status create(const TaskChoice& choice) override;
  void plan(Plan& plan) const override { ExternalEnvironment::plan(choice_.hello, plan); }
  Status bind(Arena& arena) override;
  Environment& environment() override { return external_; }
  // Known from the hello before the program runs for the task (bind).
  int action_count() override { return static_cast<int>(choice_.hello.actions); }
  int32_t state_count() const override { return static_cast<int32_t>(choice_.hello.states); }
  // Its states have no numbers rlshape knows (state_count() says 0 or the bound).
  int64_t state(int32_t) const override { return 0; }
  Status place_state(int32_t i) override;
  const TeacherPolicy* teacher() const override { return nullptr; }
  // The longest episode its hello announces.
  int32_t route_length() const override {
    return static_cast<int32_t>(choice_.hello.teacher_steps);
  }
  int teacher_action() override;
  Status record(int32_t episodes, uint8_t* frames, int32_t* actions, uint8_t* episode_starts,
                int32_t capacity, int32_t* count) override;
  Status fault() const override;
  void set_stop_flag(volatile std::sig_atomic_t* flag) override { external_.set_stop_flag(flag); }
  bool restores_state() const override { return external_.restores_state(); }

 private:
  ExternalChoice choice_;
  ExternalEnvironment external_;
  std::vector<char*> argv_;  // into choice_.argv, null-terminated
};

}  // namespace rls::tools
