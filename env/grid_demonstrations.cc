#include "env/grid_demonstrations.h"

#include "env/cell_numbering.h"
#include "env/grid_teacher.h"
#include "runtime/environment.h"

namespace rls {

int64_t demonstration_pair_count(const GridNav& env, int32_t episodes) {
  if (episodes <= 0) return 0;
  return int64_t{episodes} * env.shortest_route_length();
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

Status collect_demonstrations(GridNav& env, int32_t episodes, uint8_t* frames, int32_t* actions,
                              int32_t capacity, int32_t* count) {
  return record_teacher_episodes(env, GridTeacher(env), episodes, frames, actions, capacity, count);
}

}  // namespace rls
