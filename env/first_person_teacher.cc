#include "env/first_person_teacher.h"

namespace rls {
namespace {

// The state one action leads to, or false for forward into a wall.
bool next_state(const NavMap& map, int32_t x, int32_t y, int32_t heading, int action,
                int32_t* next_x, int32_t* next_y, int32_t* next_heading) {
  *next_x = x;
  *next_y = y;
  *next_heading = heading;
  if (action == kTurnLeft) {
    *next_heading = (heading + kHeadingCount - 1) % kHeadingCount;
    return true;
  }
  if (action == kTurnRight) {
    *next_heading = (heading + 1) % kHeadingCount;
    return true;
  }
  step_along(heading, x, y, next_x, next_y);
  return !map.blocked(*next_x, *next_y);
}

// The teacher's order of preference among equally short actions.
constexpr int kPreference[kFirstPersonActionCount] = {kMoveForward, kTurnLeft, kTurnRight};

}  // namespace

void FirstPersonTeacher::plan(const NavMap& map, Plan& plan) {
  plan.add_array("first_person_teacher.distance",
                 static_cast<size_t>(map.cell_count()) * kHeadingCount, sizeof(int32_t));
}

Status FirstPersonTeacher::bind(const FirstPersonMaze& maze, Arena& arena) {
  if (distance_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "first-person teacher: bound twice");
  }
  const NavMap& map = maze.map();
  const int32_t states = map.cell_count() * kHeadingCount;
  int32_t* distance = nullptr;
  RLS_RETURN_IF_ERROR(arena.allocate_array("first_person_teacher.distance",
                                           static_cast<size_t>(states), &distance));
  for (int32_t i = 0; i < states; ++i)
    distance[i] = -1;
  for (int32_t heading = 0; heading < kHeadingCount; ++heading)
    distance[FirstPersonMaze::state_of_cell(map.cell_index(map.goal_x, map.goal_y), heading) - 1] =
        0;
  // Ring d + 1: every unlabelled state one action of which reaches ring d. Scanning the table per
  // ring needs no queue (a 64x64 map: 16,384 states per ring, once at startup).
  bool grew = true;
  for (int32_t ring = 0; grew; ++ring) {
    grew = false;
    for (int32_t x = 0; x < map.width; ++x) {
      for (int32_t y = 0; y < map.height; ++y) {
        if (map.blocked(x, y)) continue;
        for (int32_t heading = 0; heading < kHeadingCount; ++heading) {
          int32_t& here =
              distance[FirstPersonMaze::state_of_cell(map.cell_index(x, y), heading) - 1];
          if (here >= 0) continue;
          for (int action = 0; action < kFirstPersonActionCount; ++action) {
            int32_t nx = 0, ny = 0, nh = 0;
            if (!next_state(map, x, y, heading, action, &nx, &ny, &nh)) continue;
            if (distance[FirstPersonMaze::state_of_cell(map.cell_index(nx, ny), nh) - 1] == ring) {
              here = ring + 1;
              grew = true;
              break;
            }
          }
        }
      }
    }
  }
  const int32_t start = distance[maze.state_of(map.start_x, map.start_y, map.start_heading) - 1];
  if (start < 0) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "first-person teacher: the goal (%d,%d) cannot be reached from the start "
                         "(%d,%d)",
                         map.goal_x, map.goal_y, map.start_x, map.start_y);
  }
  width_ = map.width;
  height_ = map.height;
  route_length_ = start;
  distance_ = distance;
  return Status::Ok();
}

int32_t FirstPersonTeacher::distance(int32_t x, int32_t y, int32_t heading) const {
  if (distance_ == nullptr || x < 0 || y < 0 || x >= width_ || y >= height_ || heading < 0 ||
      heading >= kHeadingCount) {
    return -1;
  }
  return distance_[(x * height_ + y) * kHeadingCount + heading];
}

int FirstPersonTeacher::action(int32_t x, int32_t y, int32_t heading) const {
  const int32_t here = distance(x, y, heading);
  if (here < 0) return kFirstPersonTeacherNoRoute;
  if (here == 0) return kTeacherAtGoal;
  for (const int action : kPreference) {
    int32_t nx = x, ny = y, nh = heading;
    if (action == kMoveForward) {
      step_along(heading, x, y, &nx, &ny);
    } else {
      nh = (heading + (action == kTurnLeft ? kHeadingCount - 1 : 1)) % kHeadingCount;
    }
    // Walls and cells outside the map have distance -1, so forward into a wall never qualifies.
    if (distance(nx, ny, nh) == here - 1) return action;
  }
  return kFirstPersonTeacherNoRoute;  // unreachable: a labelled state always has a closer one
}

int FirstPersonTeacher::action_at(int64_t state) const {
  if (distance_ == nullptr || state < 1 || state > int64_t{width_} * height_ * kHeadingCount) {
    return kFirstPersonTeacherNoRoute;
  }
  const int32_t index = static_cast<int32_t>(state - 1);
  const int32_t cell = index / kHeadingCount;
  return action(cell / height_, cell % height_, index % kHeadingCount);
}

}  // namespace rls
