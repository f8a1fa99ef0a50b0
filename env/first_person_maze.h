// FirstPersonMaze: navigation as a robot sees it, the paper's next step ("various navigation tasks
// in a more realistic simulator"), after MiniWorld's Maze tasks. The agent stands at the centre of
// a floor cell of a NavMap facing north, east, south or west, and sees only the raycast view ahead
// (env/first_person_view.h); its own position is never drawn.
//
// Actions, in MiniWorld's order: 0 turn left, 1 turn right (reward 0, the agent stays in its cell),
// 2 move forward one cell. Forward into a wall is -1 and the agent stays, as the paper's off-grid
// move; entering the goal cell is +1 and ends the episode; every other move is 0. No step limit.
//
// The state is (cell, heading): state_id() = 1 + cell_index * 4 + heading (cell_index =
// x * height + y). Every floor cell's four views are rendered once into the view cache (planned
// and carved like every block, filled by bind_view_cache at startup), so stepping never renders.
#pragma once

#include <cstdint>

#include "env/nav_map.h"
#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

enum FirstPersonAction : int {
  kTurnLeft = 0,
  kTurnRight = 1,
  kMoveForward = 2,
};
constexpr int kFirstPersonActionCount = 3;

class FirstPersonMaze final : public Environment {
 public:
  // An empty object; create() makes it a task.
  FirstPersonMaze() = default;
  // Copies `map` and puts the agent at its start; *out is replaced only when the map is usable
  // (sides in range, start and goal on floor).
  static Status create(const NavMap& map, FirstPersonMaze* out) { return create(map, true, out); }
  // The same with the wall tags (env/first_person_view.h) or, `wall_tags` false, plain walls.
  static Status create(const NavMap& map, bool wall_tags, FirstPersonMaze* out);

  int action_count() const override { return kFirstPersonActionCount; }
  void reset() override;
  // An action outside 0..2 is treated as forward into a wall (-1, the agent stays), as the grid
  // treats a bad action.
  StepResult step(int action) override;
  // The view from the current state: copied from the cache when bound, else rendered.
  void observe(uint8_t* frame) const override;
  int32_t state_id() const override { return state_of(x_, y_, heading_); }
  int64_t save_state() const override { return state_id(); }
  // kOutOfRange unless `state` is the id of a floor cell's heading.
  Status restore_state(int64_t state) override;

  // The view cache: 4 frames per floor cell ("first_person.views"), rendered by bind_view_cache.
  static void plan_view_cache(const NavMap& map, Plan& plan);
  Status bind_view_cache(Arena& arena);

  static int32_t state_of_cell(int32_t cell_index, int32_t heading) {
    return 1 + cell_index * kHeadingCount + heading;
  }
  int32_t state_of(int32_t x, int32_t y, int32_t heading) const {
    return state_of_cell(map_.cell_index(x, y), heading);
  }
  // The task's distinct states: 4 per floor cell; state(i) for i in 0..state_count()-1 lists them
  // by cell index, then heading.
  int32_t state_count() const { return free_cells_ * kHeadingCount; }
  int32_t state(int32_t i) const;
  // Puts the agent on a floor cell with a heading, without a step.
  Status place(int32_t x, int32_t y, int32_t heading);

  const NavMap& map() const { return map_; }
  bool wall_tags() const { return wall_tags_; }
  int32_t x() const { return x_; }
  int32_t y() const { return y_; }
  int32_t heading() const { return heading_; }
  bool at_goal() const { return x_ == map_.goal_x && y_ == map_.goal_y; }

 private:
  void list_view_cache(int32_t free_cells, BlockList& blocks);
  int32_t view_slot(int32_t x, int32_t y, int32_t heading) const {
    return free_index_[map_.cell_index(x, y)] * kHeadingCount + heading;
  }

  NavMap map_;
  bool wall_tags_ = true;
  int32_t free_cells_ = 0;
  // Each floor cell's rank among floor cells by cell index (-1 on walls): its views' slot / 4.
  int16_t free_index_[NavMap::kMaxCells] = {};
  int32_t x_ = 0;
  int32_t y_ = 0;
  int32_t heading_ = kHeadingNorth;
  uint8_t* views_ = nullptr;
};

}  // namespace rls
