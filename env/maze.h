// Maze: grid navigation with walls, a task beyond the paper's open grid ("various navigation
// tasks", its next step). Cells, numbers and actions are the grid's (number = (y + 1) + x * N,
// 0 LEFT .. 3 BACK); a move into a wall or off the maze gets -1 and the agent stays where it was,
// reaching the goal gets +1 and ends the episode, every other move 0. There is no step limit.
//
// The observation is the cell's number as the grid draws it (env/digit_renderer.h) with a grey
// band along every side of the frame that a move cannot cross (a wall or the edge of the maze):
// FORWARD (y + 1) is the top of the frame, BACK the bottom, LEFT and RIGHT the sides. Without the
// bands a wall would only show in the rewards; with them the agent sees the walls around it.
//
// The maze is a NavMap (env/nav_map.h: any rectangle up to 64 x 64, from a map file or a built-in
// one; the map's start heading is not used) held inside the object, so a maze needs no arena; its
// teacher (env/maze_teacher.h) plans the memory of its search. Cell numbers on a W x H map are
// (y + 1) + x * H, the grid's rule with the column's height.
#pragma once

#include <cstdint>

#include "env/cell_numbering.h"
#include "env/grid_nav.h"  // the actions (GridAction): a maze moves as the grid does
#include "env/nav_map.h"
#include "runtime/environment.h"
#include "runtime/status.h"

namespace rls {

// The grey of a wall band: between the digits' ink (0) and the paper (255), so a band is never
// mistaken for a stroke. Ink under a band stays as dark as it was.
constexpr uint8_t kMazeWallShade = 128;
constexpr int kMazeWallBandPixels = 4;

struct MazeConfig {
  static constexpr int32_t kMinSize = 2;
  static constexpr int32_t kMaxSize = 32;

  int32_t size = 0;
  // `size` rows of `size` characters, no separators, the top row (y = size - 1) first so that
  // the text reads like the frames: '.' free, '#' wall, 'S' the start, 'G' the goal (one each).
  // Read once by Maze::create; the maze keeps no pointer to it.
  const char* layout = nullptr;

  // A 5x5 maze whose goal is the paper's 5x5 goal (3,4): the walls turn the grid's 7-move route
  // into a 9-move one around them (an 11-move detour is the other way).
  static MazeConfig example();
  // size in kMinSize..kMaxSize, a layout of exactly size * size characters from ".#SG" with one
  // start and one goal. Whether the goal can be reached is the teacher's search to say.
  Status validate() const;
  // The layout as a NavMap (validate() first; the start faces north).
  NavMap to_map() const;
};

class Maze final : public Environment {
 public:
  static constexpr int32_t kMaxCells = NavMap::kMaxCells;

  // MazeConfig::example(), at its start.
  Maze();
  // Validates `config` and, only if it is valid, replaces *out with that maze at its start.
  static Status create(const MazeConfig& config, Maze* out);
  // The same from a map (its sides kMinSide..kMaxSide of NavMap, start and goal distinct floor
  // cells); a parsed map file always is one.
  static Status create(const NavMap& map, Maze* out);

  int action_count() const override { return kGridActionCount; }
  void reset() override;
  // An action outside 0..3 is treated like a move into a wall (-1, the agent stays), as the grid
  // does.
  StepResult step(int action) override;
  // The cell's number with the wall bands of blocked_sides(x(), y()).
  void observe(uint8_t* frame) const override;
  int32_t state_id() const override { return cell_number(x_, y_); }
  int64_t save_state() const override { return state_id(); }
  // kOutOfRange unless `state` is the number of a free cell.
  Status restore_state(int64_t state) override;

  int32_t cell_number(int32_t x, int32_t y) const { return rls::cell_number(x, y, map_.height); }
  // Inverse of cell_number; kOutOfRange unless number is in 1..W*H.
  Status cell_position(int32_t number, int32_t* x, int32_t* y) const;
  // Puts the agent on a free cell without a step (kOutOfRange outside or on a wall).
  Status place(int32_t x, int32_t y);

  bool inside(int32_t x, int32_t y) const { return map_.inside(x, y); }
  // True for a wall cell; false outside the maze (use blocked() for "can a move end there").
  bool wall(int32_t x, int32_t y) const;
  // Whether a move cannot end on (x, y): outside the maze or a wall.
  bool blocked(int32_t x, int32_t y) const { return map_.blocked(x, y); }
  // Bit a (1 << action) is set when `action` from (x, y) is blocked: the bands observe() draws.
  uint8_t blocked_sides(int32_t x, int32_t y) const;
  // The cell one move of `action` leads to from (x, y), blocked or not (false for a bad action).
  static bool neighbour(int32_t x, int32_t y, int action, int32_t* next_x, int32_t* next_y);

  int32_t x() const { return x_; }
  int32_t y() const { return y_; }
  bool at_goal() const { return x_ == map_.goal_x && y_ == map_.goal_y; }
  // The side of a square maze (its width; see width() and height() for a rectangle).
  int32_t size() const { return map_.width; }
  int32_t width() const { return map_.width; }
  int32_t height() const { return map_.height; }
  int32_t cell_count() const { return map_.cell_count(); }
  int32_t free_cell_count() const { return map_.free_cell_count(); }
  int32_t start_x() const { return map_.start_x; }
  int32_t start_y() const { return map_.start_y; }
  int32_t goal_x() const { return map_.goal_x; }
  int32_t goal_y() const { return map_.goal_y; }
  const NavMap& map() const { return map_; }

 private:
  NavMap map_;
  int32_t x_ = 0;
  int32_t y_ = 0;
};

// Draws the bands of `sides` (bit a: action a is blocked) over a rendered frame: every pixel of a
// band becomes min(pixel, kMazeWallShade).
void draw_maze_wall_bands(uint8_t sides, uint8_t* frame);

}  // namespace rls
