#include "env/grid_demonstrations.h"

namespace rls {

int64_t demonstration_pair_count(const GridNav& env, int32_t episodes) {
  if (episodes <= 0) return 0;
  return int64_t{episodes} * env.shortest_route_length();
}

Status collect_demonstrations(GridNav& env, int32_t episodes, uint8_t* frames, int32_t* actions,
                              int32_t capacity, int32_t* count) {
  return record_teacher_episodes(env, GridTeacher(env), episodes, frames, actions, capacity, count);
}

}  // namespace rls
