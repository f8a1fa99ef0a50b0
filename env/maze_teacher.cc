#include "env/maze_teacher.h"

#include "env/cell_numbering.h"

namespace rls {

void MazeTeacher::plan(const Maze& maze, Plan& plan) {
  plan.add_array("maze_teacher.distance", static_cast<size_t>(maze.cell_count()), sizeof(int32_t));
}

Status MazeTeacher::bind(const Maze& maze, Arena& arena) {
  if (distance_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "maze teacher: bound twice");
  }
  const int32_t n = maze.height();  // cell index x * height + y
  const int32_t cells = maze.cell_count();
  int32_t* distance = nullptr;
  RLS_RETURN_IF_ERROR(
      arena.allocate_array("maze_teacher.distance", static_cast<size_t>(cells), &distance));
  for (int32_t i = 0; i < cells; ++i)
    distance[i] = -1;
  // Breadth-first, one ring at a time: ring d + 1 is every unlabelled free neighbour of ring d.
  // Scanning the table for ring d instead of keeping a queue costs O(cells) per ring (a 32x32
  // maze: at most 1,024 rings of 1,024 cells, once at startup) and needs no memory but the table.
  distance[maze.goal_x() * n + maze.goal_y()] = 0;
  bool grew = true;
  for (int32_t ring = 0; grew; ++ring) {
    grew = false;
    for (int32_t x = 0; x < maze.width(); ++x) {
      for (int32_t y = 0; y < n; ++y) {
        if (distance[x * n + y] != ring) continue;
        for (int action = 0; action < maze.action_count(); ++action) {
          int32_t next_x = 0;
          int32_t next_y = 0;
          Maze::neighbour(x, y, action, &next_x, &next_y);
          if (maze.blocked(next_x, next_y) || distance[next_x * n + next_y] >= 0) continue;
          distance[next_x * n + next_y] = ring + 1;
          grew = true;
        }
      }
    }
  }
  if (distance[maze.start_x() * n + maze.start_y()] < 0) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "maze teacher: the goal (%d,%d) cannot be reached from the start (%d,%d)",
                         maze.goal_x(), maze.goal_y(), maze.start_x(), maze.start_y());
  }
  width_ = maze.width();
  height_ = n;
  start_x_ = maze.start_x();
  start_y_ = maze.start_y();
  distance_ = distance;
  return Status::Ok();
}

int32_t MazeTeacher::distance(int32_t x, int32_t y) const {
  if (distance_ == nullptr || x < 0 || y < 0 || x >= width_ || y >= height_) return -1;
  return distance_[x * height_ + y];
}

int MazeTeacher::action(int32_t x, int32_t y) const {
  const int32_t here = distance(x, y);
  if (here < 0) return kMazeTeacherNoRoute;
  if (here == 0) return kTeacherAtGoal;
  for (int action = 0; action < kGridActionCount; ++action) {
    int32_t next_x = 0;
    int32_t next_y = 0;
    Maze::neighbour(x, y, action, &next_x, &next_y);
    // Walls and cells outside the maze have distance -1, so only a free neighbour qualifies.
    if (distance(next_x, next_y) == here - 1) return action;
  }
  return kMazeTeacherNoRoute;  // unreachable: a labelled cell always has a closer neighbour
}

int MazeTeacher::action_at(int64_t state) const {
  int32_t x = 0;
  int32_t y = 0;
  if (!state_position("maze", state, width_, height_, &x, &y).ok()) return kMazeTeacherNoRoute;
  return action(x, y);
}

int64_t maze_demonstration_pair_count(const MazeTeacher& teacher, int32_t episodes) {
  if (episodes <= 0 || teacher.route_length() < 0) return 0;
  return int64_t{episodes} * teacher.route_length();
}

Status collect_maze_demonstrations(Maze& maze, const MazeTeacher& teacher, int32_t episodes,
                                   uint8_t* frames, int32_t* actions, int32_t capacity,
                                   int32_t* count) {
  return record_teacher_episodes(maze, teacher, episodes, frames, actions, capacity, count);
}

}  // namespace rls
