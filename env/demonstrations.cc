#include "env/demonstrations.h"

#include "env/teacher.h"
#include "runtime/environment.h"

namespace rls {

int64_t demonstration_pair_count(const GridNav& env, int32_t episodes) {
  if (episodes <= 0) return 0;
  return int64_t{episodes} * env.shortest_route_length();
}

Status collect_demonstrations(GridNav& env, int32_t episodes, uint8_t* frames, int32_t* actions,
                              int32_t capacity, int32_t* count) {
  if (count == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "demonstrations: count is null");
  }
  *count = 0;
  if (episodes < 0) {
    return Status::Error(StatusCode::kInvalidArgument, "demonstrations: %d episodes", episodes);
  }
  const int64_t needed = demonstration_pair_count(env, episodes);
  if (needed > capacity) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "demonstrations: need %s pairs (%d episodes x %d steps), capacity %s",
                         grouped(static_cast<uint64_t>(needed)).text, episodes,
                         env.shortest_route_length(),
                         grouped(static_cast<uint64_t>(capacity < 0 ? 0 : capacity)).text);
  }
  if (needed > 0 && (frames == nullptr || actions == nullptr)) {
    return Status::Error(StatusCode::kInvalidArgument, "demonstrations: null frames or actions");
  }
  const GridConfig& config = env.config();
  int32_t written = 0;
  for (int32_t episode = 0; episode < episodes; ++episode) {
    env.reset();
    bool terminal = false;
    // The teacher walks a shortest route, so the bound only guards against a broken environment.
    for (int32_t step = 0; step < env.shortest_route_length() && !terminal; ++step) {
      const int action = teacher_action(env.x(), env.y(), config.goal_x, config.goal_y);
      env.observe(frames + static_cast<int64_t>(written) * kFrameBytes);
      actions[written++] = action;
      const StepResult result = env.step(action);
      terminal = result.terminal;
    }
    if (!terminal) {
      env.reset();
      *count = written;
      return Status::Error(StatusCode::kFailedPrecondition,
                           "demonstrations: teacher missed the goal in episode %d", episode);
    }
  }
  env.reset();
  *count = written;
  return Status::Ok();
}

}  // namespace rls
