#include "env/grid_teacher.h"

#include "env/cell_numbering.h"

namespace rls {

int teacher_action(int32_t x, int32_t y, int32_t goal_x, int32_t goal_y) {
  const int horizontal = goal_x > x ? kActionRight : kActionLeft;
  const int vertical = goal_y > y ? kActionForward : kActionBack;
  if (x == goal_x && y == goal_y) return kTeacherAtGoal;
  if (x == goal_x) return vertical;
  if (y == goal_y) return horizontal;
  return x > y ? vertical : horizontal;
}

int GridTeacher::action_at(int64_t state) const {
  int32_t x = 0;
  int32_t y = 0;
  if (!state_position("grid", state, config_.size, config_.size, &x, &y).ok()) return -2;
  return teacher_action(x, y, config_.goal_x, config_.goal_y);
}

int32_t GridTeacher::route_length() const {
  const int32_t dx = config_.goal_x - config_.start_x;
  const int32_t dy = config_.goal_y - config_.start_y;
  return (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy);
}

}  // namespace rls
