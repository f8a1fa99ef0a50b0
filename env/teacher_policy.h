// TeacherPolicy: the one interface of every task's teacher (the grid's staircase, the maze's and
// the first-person maze's searches, a new task's own): the action it takes in a state given by the
// environment's own state id (Environment::save_state), and the length of its route from the
// start. record_teacher_episodes is the one episode recorder; it runs any teacher on any
// Environment, so a new task's demonstrations need only its teacher.
#pragma once

#include <cstdint>

#include "runtime/environment.h"
#include "runtime/status.h"

namespace rls {

// Every teacher's action at the goal: it takes none there.
constexpr int kTeacherAtGoal = -1;

class TeacherPolicy {
 public:
  // The teacher's action in `state`; negative where it has none (the goal, a state off its map).
  virtual int action_at(int64_t state) const = 0;
  // Actions from the start to the goal: the length of every episode.
  virtual int32_t route_length() const = 0;

 protected:
  ~TeacherPolicy() = default;
};

// Runs `episodes` teacher episodes from env's start and writes pair i as frame i (kFrameBytes at
// frames + i * kFrameBytes, as env.observe draws it) and actions[i]; the goal is never recorded.
// capacity is the number of pairs both arrays hold; if it is smaller than episodes *
// route_length() nothing is written and kOutOfMemory gives both numbers. *count receives the pairs
// written. env is left reset at its start.
Status record_teacher_episodes(Environment& env, const TeacherPolicy& teacher, int32_t episodes,
                               uint8_t* frames, int32_t* actions, int32_t capacity, int32_t* count);

}  // namespace rls
