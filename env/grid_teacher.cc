#include "env/grid_teacher.h"

#include "env/grid_nav.h"

namespace rls {

int teacher_action(int32_t x, int32_t y, int32_t goal_x, int32_t goal_y) {
  const int horizontal = goal_x > x ? kActionRight : kActionLeft;
  const int vertical = goal_y > y ? kActionForward : kActionBack;
  if (x == goal_x && y == goal_y) return kTeacherAtGoal;
  if (x == goal_x) return vertical;
  if (y == goal_y) return horizontal;
  return x > y ? vertical : horizontal;
}

}  // namespace rls
