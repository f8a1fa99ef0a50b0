// The maze's teacher: a shortest path found by breadth-first search, and its demonstrations.
// bind() labels every free cell with its number of moves to the goal (a search outward from the
// goal: a move between two free cells is allowed both ways, so distances to the goal are
// distances from it). From any cell the teacher then takes the first action, in the order LEFT,
// RIGHT, FORWARD, BACK, that leads one move closer: a shortest route, the same every episode.
// The distance table is planned and carved from the caller's arena, like every other block.
#pragma once

#include <cstdint>

#include "env/maze.h"
#include "env/teacher_policy.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

// The teacher's action on a wall or on a free cell the goal cannot be reached from.
constexpr int kMazeTeacherNoRoute = -2;

class MazeTeacher final : public TeacherPolicy {
 public:
  // Block "maze_teacher.distance": one int32 per cell of the maze.
  static void plan(const Maze& maze, Plan& plan);
  // Carves the table, searches, and fails with kFailedPrecondition when the goal cannot be reached
  // from the start (then no demonstration exists; the maze is as bad as a malformed one).
  Status bind(const Maze& maze, Arena& arena);

  // kTeacherAtGoal at the goal, kMazeTeacherNoRoute on walls, outside the maze and on cells cut
  // off from the goal; otherwise the action (GridAction) of a shortest route.
  int action(int32_t x, int32_t y) const;
  // Moves from (x, y) to the goal on a shortest route; -1 where action() is kMazeTeacherNoRoute.
  int32_t distance(int32_t x, int32_t y) const;
  // TeacherPolicy: states are the maze's cell numbers. distance() from the start is the length of
  // the teacher's every episode.
  int action_at(int64_t state) const override;
  int32_t route_length() const override { return distance(start_x_, start_y_); }

 private:
  int32_t width_ = 0;
  int32_t height_ = 0;
  int32_t start_x_ = 0;
  int32_t start_y_ = 0;
  int32_t* distance_ = nullptr;  // by x * height + y; -1 unreached
};

// Pairs that `episodes` teacher episodes produce: episodes * route_length(); 0 for episodes <= 0.
int64_t maze_demonstration_pair_count(const MazeTeacher& teacher, int32_t episodes);

// Runs `episodes` teacher episodes from the maze's start and writes pair i as frame i (kFrameBytes
// at frames + i * kFrameBytes, as Maze::observe draws it) and actions[i]; the goal is never
// recorded. capacity is the number of pairs both arrays hold; if it is smaller than
// maze_demonstration_pair_count() nothing is written and kOutOfMemory gives both numbers.
// *count receives the number of pairs written. The maze is left reset at its start. `teacher`
// must be bound to this maze. record_teacher_episodes with the maze's teacher.
Status collect_maze_demonstrations(Maze& maze, const MazeTeacher& teacher, int32_t episodes,
                                   uint8_t* frames, int32_t* actions, int32_t capacity,
                                   int32_t* count);

}  // namespace rls
