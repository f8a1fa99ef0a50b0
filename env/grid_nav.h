// GridNav: the paper's N x N grid navigation task. The agent sees only the 84x84 image of the
// current cell's number; it moves one cell per action, gets +1 (terminal) at the goal, -1 for a
// move off the grid (it stays put, the episode goes on) and 0 otherwise.
#pragma once

#include <cstdint>

#include "env/cell_numbering.h"
#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls {

// The action numbering of the reference; FORWARD is y + 1 (up the page in the paper's Fig. 2).
enum GridAction : int {
  kActionLeft = 0,     // x - 1
  kActionRight = 1,    // x + 1
  kActionForward = 2,  // y + 1
  kActionBack = 3,     // y - 1
};
constexpr int kGridActionCount = 4;

struct GridConfig {
  static constexpr int32_t kMinSize = 2;
  // Numbers up to 1000 * 1000 = 1,000,000 are what the renderer is built (and tested) to draw
  // legibly.
  static constexpr int32_t kMaxSize = 1000;

  int32_t size = 5;
  int32_t start_x = 0;
  int32_t start_y = 0;
  int32_t goal_x = 3;
  int32_t goal_y = 4;

  // The paper's layout: start (0,0), goal (size-2, size-1). Not validated; GridNav::create checks.
  static GridConfig paper(int32_t size);
  // size in kMinSize..kMaxSize, start and goal inside the grid and distinct.
  Status validate() const;
};

class GridNav final : public Environment {
 public:
  // The paper's 5x5 grid, at its start.
  GridNav();
  // Validates `config` and, only if it is valid, replaces *out with a grid at its start.
  static Status create(const GridConfig& config, GridNav* out);

  int action_count() const override { return kGridActionCount; }
  void reset() override;
  // An action outside 0..3 is treated like a move off the grid (-1, agent stays): it cannot happen
  // with a well-formed agent, and a loud reward is easier to spot in logs than a silent no-op.
  StepResult step(int action) override;
  // The current cell's number drawn by render_cell_number() (copied from the frame cache when
  // one is bound: the same bytes).
  void observe(uint8_t* frame) const override;

  // An optional cache of every cell's frame (N*N frames: 1.6 MB for 15x15), so that each state is
  // rendered once per run instead of at every step (a render costs far more than a copy:
  // BENCHMARKS.md). Planned and carved like every other block; a grid without one renders each
  // time (firmware, tests).
  static void plan_frame_cache(const GridConfig& config, Plan& plan);
  Status bind_frame_cache(Arena& arena);
  int32_t state_id() const override { return cell_number(x_, y_); }
  // The cell number is the task's whole state, so checkpoints store it and put it back.
  int64_t save_state() const override { return state_id(); }
  Status restore_state(int64_t state) override;

  // env/cell_numbering.h: (0,0) is 1 and numbers run up each column.
  int32_t cell_number(int32_t x, int32_t y) const { return rls::cell_number(x, y, config_.size); }
  // Inverse of cell_number; kOutOfRange unless number is in 1..N^2.
  Status cell_position(int32_t number, int32_t* x, int32_t* y) const;
  // Puts the agent on (x, y) without a step, e.g. to evaluate or render an arbitrary state.
  Status place(int32_t x, int32_t y);

  int32_t x() const { return x_; }
  int32_t y() const { return y_; }
  bool at_goal() const { return x_ == config_.goal_x && y_ == config_.goal_y; }
  int32_t size() const { return config_.size; }
  int32_t cell_count() const { return config_.size * config_.size; }
  const GridConfig& config() const { return config_; }
  // Manhattan distance start -> goal: the length of every shortest route (2N - 3 for the paper's
  // layout), since the grid has no obstacles.
  int32_t shortest_route_length() const;

 private:
  explicit GridNav(const GridConfig& config);
  // The frame cache's blocks for a size x size grid, walked by both plan_frame_cache() and
  // bind_frame_cache(), carved into the two members below.
  void list_frame_cache(int32_t size, BlockList& blocks);
  bool inside(int32_t x, int32_t y) const {
    return x >= 0 && y >= 0 && x < config_.size && y < config_.size;
  }

  GridConfig config_;
  int32_t x_ = 0;
  int32_t y_ = 0;
  // The frame cache: frames by cell number - 1, and whether each is rendered yet. Filling it is
  // not a change of the task's state, hence mutable under the const observe().
  mutable uint8_t* frame_cache_ = nullptr;
  mutable uint8_t* frame_rendered_ = nullptr;
};

}  // namespace rls
