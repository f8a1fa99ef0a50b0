// The grid's teacher, the paper's: a fixed staircase policy that walks from the start to the goal
// along a shortest route. Its actions are the targets of the potential network P.
#pragma once

#include <cstdint>

#include "env/grid_nav.h"
#include "env/teacher_policy.h"

namespace rls {

// The action the teacher takes at (x, y). While neither coordinate equals the goal's it steps
// vertically if x > y, else horizontally (the paper's rule: from (0,0) RIGHT, FORWARD, RIGHT, ...);
// then straight along the remaining axis. Each step is taken towards the goal, so goals left of or
// below the agent are reached too, always in |dx| + |dy| steps. kTeacherAtGoal at the goal itself.
int teacher_action(int32_t x, int32_t y, int32_t goal_x, int32_t goal_y);

// The staircase as a TeacherPolicy: states are the grid's cell numbers. It holds only the grid's
// sides and goal, so it can be made wherever a grid is.
class GridTeacher final : public TeacherPolicy {
 public:
  explicit GridTeacher(const GridNav& grid) : config_(grid.config()) {}
  // kTeacherAtGoal at the goal, -2 for a number that is no cell of the grid.
  int action_at(int64_t state) const override;
  int32_t route_length() const override;

 private:
  GridConfig config_;
};

}  // namespace rls
