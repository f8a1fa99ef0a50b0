// The first-person maze's teacher: shortest action sequences over (cell, heading), found by
// breadth-first search. bind() labels every state with its number of actions to the goal (ring
// by ring outward from the goal's four headings, each turn and each forward move one action).
// From any state the teacher then takes the first action, in the order FORWARD, TURN LEFT,
// TURN RIGHT, that leads one action closer: a shortest route that moves before it turns, the
// same every episode. The distance table is planned and carved from the caller's arena.
#pragma once

#include <cstdint>

#include "env/first_person_maze.h"
#include "env/teacher_policy.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

// The teacher's action where it has none: a wall, outside the map, a state cut off from the goal.
constexpr int kFirstPersonTeacherNoRoute = -2;

class FirstPersonTeacher final : public TeacherPolicy {
 public:
  // Block "first_person_teacher.distance": one int32 per (cell, heading) of the map.
  static void plan(const NavMap& map, Plan& plan);
  // Carves the table and searches; kFailedPrecondition when the goal cannot be reached from the
  // start.
  Status bind(const FirstPersonMaze& maze, Arena& arena);

  // kTeacherAtGoal (-1) in the goal cell, kFirstPersonTeacherNoRoute where no route exists,
  // else the FirstPersonAction of a shortest route.
  int action(int32_t x, int32_t y, int32_t heading) const;
  // Actions from (x, y, heading) to the goal on a shortest route; -1 where none exists.
  int32_t distance(int32_t x, int32_t y, int32_t heading) const;

  // TeacherPolicy: states are FirstPersonMaze::state_id() values.
  int action_at(int64_t state) const override;
  int32_t route_length() const override { return route_length_; }

 private:
  int32_t width_ = 0;
  int32_t height_ = 0;
  int32_t route_length_ = -1;
  int32_t* distance_ = nullptr;  // by state_id - 1; -1 unreached
};

}  // namespace rls
