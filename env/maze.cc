#include "env/maze.h"

#include "env/digit_renderer.h"

namespace rls {

MazeConfig MazeConfig::example() {
  MazeConfig config;
  config.size = 5;
  config.layout =
      "...G."   // y = 4
      ".###."   // y = 3
      "...#."   // y = 2
      "##.#."   // y = 1
      "S....";  // y = 0
  return config;
}

Status MazeConfig::validate() const {
  if (size < kMinSize || size > kMaxSize) {
    return Status::Error(StatusCode::kOutOfRange, "maze: size %d outside %d..%d", size, kMinSize,
                         kMaxSize);
  }
  if (layout == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "maze: no layout");
  }
  const int32_t cells = size * size;
  int32_t starts = 0;
  int32_t goals = 0;
  for (int32_t i = 0; i < cells; ++i) {
    const char c = layout[i];
    if (c == '\0') {
      return Status::Error(StatusCode::kInvalidArgument,
                           "maze: layout has %d characters, a %dx%d maze needs %d", i, size, size,
                           cells);
    }
    if (c == 'S') ++starts;
    if (c == 'G') ++goals;
    if (c != '.' && c != '#' && c != 'S' && c != 'G') {
      return Status::Error(StatusCode::kInvalidArgument,
                           "maze: character %d of the layout (row %d, column %d) is 0x%02x, not "
                           "one of . # S G",
                           i, i / size, i % size, static_cast<unsigned>(static_cast<uint8_t>(c)));
    }
  }
  if (layout[cells] != '\0') {
    return Status::Error(StatusCode::kInvalidArgument,
                         "maze: layout is longer than the %d characters of a %dx%d maze", cells,
                         size, size);
  }
  if (starts != 1 || goals != 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "maze: layout has %d starts (S) and %d goals (G), needs one of each",
                         starts, goals);
  }
  return Status::Ok();
}

NavMap MazeConfig::to_map() const {
  NavMap map;
  map.width = size;
  map.height = size;
  for (int32_t row = 0; row < size; ++row) {
    const int32_t y = size - 1 - row;
    for (int32_t x = 0; x < size; ++x) {
      const char c = layout[row * size + x];
      map.walls[map.cell_index(x, y)] = c == '#' ? 1 : 0;
      if (c == 'S') {
        map.start_x = x;
        map.start_y = y;
      } else if (c == 'G') {
        map.goal_x = x;
        map.goal_y = y;
      }
    }
  }
  return map;
}

Maze::Maze() {
  // The example is valid (tests/env/maze_test.cc holds it to that).
  (void)create(MazeConfig::example(), this);
}

Status Maze::create(const MazeConfig& config, Maze* out) {
  if (out == nullptr) return Status::Error(StatusCode::kInvalidArgument, "maze: out is null");
  RLS_RETURN_IF_ERROR(config.validate());
  return create(config.to_map(), out);
}

Status Maze::create(const NavMap& map, Maze* out) {
  if (out == nullptr) return Status::Error(StatusCode::kInvalidArgument, "maze: out is null");
  if (map.width < NavMap::kMinSide || map.width > NavMap::kMaxSide ||
      map.height < NavMap::kMinSide || map.height > NavMap::kMaxSide) {
    return Status::Error(StatusCode::kOutOfRange, "maze: a %dx%d map (each side must be %d..%d)",
                         map.width, map.height, NavMap::kMinSide, NavMap::kMaxSide);
  }
  if (map.blocked(map.start_x, map.start_y) || map.blocked(map.goal_x, map.goal_y) ||
      (map.start_x == map.goal_x && map.start_y == map.goal_y)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "maze: start (%d,%d) and goal (%d,%d) must be distinct floor cells",
                         map.start_x, map.start_y, map.goal_x, map.goal_y);
  }
  out->map_ = map;
  out->reset();
  return Status::Ok();
}

void Maze::reset() {
  x_ = map_.start_x;
  y_ = map_.start_y;
}

bool Maze::neighbour(int32_t x, int32_t y, int action, int32_t* next_x, int32_t* next_y) {
  *next_x = x;
  *next_y = y;
  switch (action) {
    case kActionLeft:
      --*next_x;
      return true;
    case kActionRight:
      ++*next_x;
      return true;
    case kActionForward:
      ++*next_y;
      return true;
    case kActionBack:
      --*next_y;
      return true;
    default:
      return false;
  }
}

StepResult Maze::step(int action) {
  int32_t next_x = 0;
  int32_t next_y = 0;
  if (!neighbour(x_, y_, action, &next_x, &next_y) || blocked(next_x, next_y)) {
    return {-1.0f, false};
  }
  x_ = next_x;
  y_ = next_y;
  if (at_goal()) return {1.0f, true};
  return {0.0f, false};
}

bool Maze::wall(int32_t x, int32_t y) const {
  return inside(x, y) && map_.walls[map_.cell_index(x, y)] != 0;
}

uint8_t Maze::blocked_sides(int32_t x, int32_t y) const {
  uint8_t sides = 0;
  for (int action = 0; action < kGridActionCount; ++action) {
    int32_t next_x = 0;
    int32_t next_y = 0;
    neighbour(x, y, action, &next_x, &next_y);
    if (blocked(next_x, next_y)) sides = static_cast<uint8_t>(sides | (1u << action));
  }
  return sides;
}

void draw_maze_wall_bands(uint8_t sides, uint8_t* frame) {
  for (int row = 0; row < kFrameSide; ++row) {
    for (int column = 0; column < kFrameSide; ++column) {
      const bool band =
          ((sides & (1u << kActionLeft)) != 0 && column < kMazeWallBandPixels) ||
          ((sides & (1u << kActionRight)) != 0 && column >= kFrameSide - kMazeWallBandPixels) ||
          ((sides & (1u << kActionForward)) != 0 && row < kMazeWallBandPixels) ||
          ((sides & (1u << kActionBack)) != 0 && row >= kFrameSide - kMazeWallBandPixels);
      uint8_t& pixel = frame[row * kFrameSide + column];
      if (band && pixel > kMazeWallShade) pixel = kMazeWallShade;
    }
  }
}

void Maze::observe(uint8_t* frame) const {
  render_cell_number(static_cast<uint32_t>(state_id()), frame);
  draw_maze_wall_bands(blocked_sides(x_, y_), frame);
}

Status Maze::cell_position(int32_t number, int32_t* x, int32_t* y) const {
  return rls::cell_position("maze", number, map_.width, map_.height, x, y);
}

Status Maze::place(int32_t x, int32_t y) {
  RLS_RETURN_IF_ERROR(check_inside("maze", x, y, map_.width, map_.height));
  if (wall(x, y)) {
    return Status::Error(StatusCode::kOutOfRange, "maze: (%d,%d) is a wall", x, y);
  }
  x_ = x;
  y_ = y;
  return Status::Ok();
}

Status Maze::restore_state(int64_t state) {
  int32_t x = 0;
  int32_t y = 0;
  RLS_RETURN_IF_ERROR(state_position("maze", state, map_.width, map_.height, &x, &y));
  return place(x, y);
}

}  // namespace rls
