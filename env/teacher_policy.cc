#include "env/teacher_policy.h"

namespace rls {

Status record_teacher_episodes(Environment& env, const TeacherPolicy& teacher, int32_t episodes,
                               uint8_t* frames, int32_t* actions, int32_t capacity,
                               int32_t* count) {
  if (count == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "demonstrations: count is null");
  }
  *count = 0;
  if (episodes < 0) {
    return Status::Error(StatusCode::kInvalidArgument, "demonstrations: %d episodes", episodes);
  }
  const int32_t route = teacher.route_length();
  if (route <= 0) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "demonstrations: the teacher has no route (%d)", route);
  }
  const int64_t needed = int64_t{episodes} * route;
  if (needed > capacity) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "demonstrations: need %s pairs (%d episodes x %d steps), capacity %s",
                         grouped(static_cast<uint64_t>(needed)).text, episodes, route,
                         grouped(static_cast<uint64_t>(capacity < 0 ? 0 : capacity)).text);
  }
  if (needed > 0 && (frames == nullptr || actions == nullptr)) {
    return Status::Error(StatusCode::kInvalidArgument, "demonstrations: null frames or actions");
  }
  int32_t written = 0;
  for (int32_t episode = 0; episode < episodes; ++episode) {
    env.reset();
    bool terminal = false;
    // The bound only guards against a teacher of another task.
    for (int32_t step = 0; step < route && !terminal; ++step) {
      const int action = teacher.action_at(env.save_state());
      if (action < 0) break;
      env.observe(frames + static_cast<int64_t>(written) * kFrameBytes);
      actions[written++] = action;
      terminal = env.step(action).terminal;
    }
    if (!terminal) {
      env.reset();
      *count = written;
      return Status::Error(StatusCode::kFailedPrecondition,
                           "demonstrations: the teacher missed the goal in episode %d", episode);
    }
  }
  env.reset();
  *count = written;
  return Status::Ok();
}

}  // namespace rls
