// The teacher of the paper: a fixed staircase policy that walks from the start to the goal along a
// shortest route. Its actions are the targets of the potential network P.
#pragma once

#include <cstdint>

namespace rls {

constexpr int kTeacherAtGoal = -1;

// The action the teacher takes at (x, y). While neither coordinate equals the goal's it steps
// vertically if x > y, else horizontally (the paper's rule: from (0,0) RIGHT, FORWARD, RIGHT, ...);
// then straight along the remaining axis. Each step is taken towards the goal, so goals left of or
// below the agent are reached too, always in |dx| + |dy| steps. kTeacherAtGoal at the goal itself.
int teacher_action(int32_t x, int32_t y, int32_t goal_x, int32_t goal_y);

}  // namespace rls
