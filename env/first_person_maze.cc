#include "env/first_person_maze.h"

#include <cstring>

#include "env/first_person_view.h"

namespace rls {

Status FirstPersonMaze::create(const NavMap& map, bool wall_tags, FirstPersonMaze* out) {
  if (out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "first-person maze: out is null");
  }
  if (map.width < NavMap::kMinSide || map.width > NavMap::kMaxSide ||
      map.height < NavMap::kMinSide || map.height > NavMap::kMaxSide) {
    return Status::Error(StatusCode::kOutOfRange,
                         "first-person maze: a %dx%d map (each side must be %d..%d)", map.width,
                         map.height, NavMap::kMinSide, NavMap::kMaxSide);
  }
  if (map.blocked(map.start_x, map.start_y) || map.blocked(map.goal_x, map.goal_y) ||
      (map.start_x == map.goal_x && map.start_y == map.goal_y) || map.start_heading < 0 ||
      map.start_heading >= kHeadingCount) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "first-person maze: start (%d,%d) heading %d and goal (%d,%d) must be "
                         "distinct floor cells",
                         map.start_x, map.start_y, map.start_heading, map.goal_x, map.goal_y);
  }
  if (out->views_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "first-person maze: its view cache is bound to another map");
  }
  FirstPersonMaze& maze = *out;
  maze.map_ = map;
  maze.wall_tags_ = wall_tags;
  maze.free_cells_ = 0;
  for (int32_t i = 0; i < map.cell_count(); ++i) {
    maze.free_index_[i] =
        map.walls[i] != 0 ? int16_t{-1} : static_cast<int16_t>(maze.free_cells_++);
  }
  maze.reset();
  return Status::Ok();
}

void FirstPersonMaze::reset() {
  x_ = map_.start_x;
  y_ = map_.start_y;
  heading_ = map_.start_heading;
}

StepResult FirstPersonMaze::step(int action) {
  switch (action) {
    case kTurnLeft:
      heading_ = (heading_ + kHeadingCount - 1) % kHeadingCount;
      return {0.0f, false};
    case kTurnRight:
      heading_ = (heading_ + 1) % kHeadingCount;
      return {0.0f, false};
    case kMoveForward: {
      int32_t next_x = 0;
      int32_t next_y = 0;
      step_along(heading_, x_, y_, &next_x, &next_y);
      if (map_.blocked(next_x, next_y)) return {-1.0f, false};
      x_ = next_x;
      y_ = next_y;
      if (at_goal()) return {1.0f, true};
      return {0.0f, false};
    }
    default:
      return {-1.0f, false};
  }
}

void FirstPersonMaze::observe(uint8_t* frame) const {
  if (views_ == nullptr) {
    render_first_person_view(map_, x_, y_, heading_, wall_tags_, frame);
    return;
  }
  std::memcpy(frame, views_ + static_cast<size_t>(view_slot(x_, y_, heading_)) * kFrameBytes,
              kFrameBytes);
}

void FirstPersonMaze::list_view_cache(int32_t free_cells, BlockList& blocks) {
  blocks.add("views", static_cast<size_t>(free_cells) * kHeadingCount, &views_, kFrameBytes);
}

void FirstPersonMaze::plan_view_cache(const NavMap& map, Plan& plan) {
  // Only the sizes are read: the target of a sizing object is never written.
  FirstPersonMaze sizing;
  BlockList blocks("first_person");
  sizing.list_view_cache(map.free_cell_count(), blocks);
  blocks.plan(plan);
}

Status FirstPersonMaze::bind_view_cache(Arena& arena) {
  if (views_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "first-person maze: views bound twice");
  }
  BlockList blocks("first_person");
  list_view_cache(free_cells_, blocks);
  const Status status = blocks.bind(arena);
  if (!status.ok()) {
    views_ = nullptr;  // without the block every view is rendered when observed
    return status;
  }
  for (int32_t x = 0; x < map_.width; ++x) {
    for (int32_t y = 0; y < map_.height; ++y) {
      if (map_.blocked(x, y)) continue;
      for (int32_t heading = 0; heading < kHeadingCount; ++heading) {
        render_first_person_view(
            map_, x, y, heading, wall_tags_,
            views_ + static_cast<size_t>(view_slot(x, y, heading)) * kFrameBytes);
      }
    }
  }
  return Status::Ok();
}

int32_t FirstPersonMaze::state(int32_t i) const {
  if (i < 0 || i >= state_count()) return 0;
  const int32_t rank = i / kHeadingCount;
  for (int32_t cell = 0; cell < map_.cell_count(); ++cell) {
    if (free_index_[cell] == rank) return state_of_cell(cell, i % kHeadingCount);
  }
  return 0;
}

Status FirstPersonMaze::place(int32_t x, int32_t y, int32_t heading) {
  if (!map_.inside(x, y) || map_.blocked(x, y) || heading < 0 || heading >= kHeadingCount) {
    return Status::Error(StatusCode::kOutOfRange,
                         "first-person maze: (%d,%d) heading %d is not a floor cell's heading of "
                         "the %dx%d map",
                         x, y, heading, map_.width, map_.height);
  }
  x_ = x;
  y_ = y;
  heading_ = heading;
  return Status::Ok();
}

Status FirstPersonMaze::restore_state(int64_t state) {
  const int64_t states = int64_t{map_.cell_count()} * kHeadingCount;
  if (state < 1 || state > states) {
    return Status::Error(StatusCode::kOutOfRange, "first-person maze: state %lld outside 1..%lld",
                         static_cast<long long>(state), static_cast<long long>(states));
  }
  const int32_t index = static_cast<int32_t>(state - 1);
  const int32_t cell = index / kHeadingCount;
  return place(cell / map_.height, cell % map_.height, index % kHeadingCount);
}

}  // namespace rls
