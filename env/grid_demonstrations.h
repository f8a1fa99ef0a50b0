// The grid's demonstrations: episodes of its teacher (env/grid_teacher.h) from the start,
// recorded as (frame, action) pairs into caller-given storage; they are the training set of the
// potential network P. The goal state is never recorded (the teacher takes no action there).
#pragma once

#include <cstdint>

#include "env/grid_nav.h"
#include "env/grid_teacher.h"
#include "runtime/status.h"

namespace rls {

// Pairs that `episodes` teacher episodes produce on env's grid: episodes * route length
// (5 * (2N - 3) for the paper's layout). 0 for episodes <= 0.
int64_t demonstration_pair_count(const GridNav& env, int32_t episodes);

// Runs `episodes` teacher episodes from env's start and writes pair i as frame i (kFrameBytes at
// frames + i * kFrameBytes) and actions[i]. capacity is the number of pairs both arrays hold; if it
// is smaller than demonstration_pair_count() nothing is written and kOutOfMemory gives both
// numbers. *count receives the number of pairs written. env is left reset at its start.
// record_teacher_episodes with the GridTeacher.
Status collect_demonstrations(GridNav& env, int32_t episodes, uint8_t* frames, int32_t* actions,
                              int32_t capacity, int32_t* count);

}  // namespace rls
