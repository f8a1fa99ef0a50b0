#include "env/grid_nav.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "tests/bind_matches_plan.h"

namespace rls {
namespace {

GridNav make_paper_grid(int32_t n) {
  GridNav grid;
  const Status status = GridNav::create(GridConfig::paper(n), &grid);
  EXPECT_TRUE(status.ok()) << status.message();
  return grid;
}

// Breadth-first search over the environment's own transitions, independent of any formula for the
// route length: the reference the teacher and shortest_route_length() are held against.
int32_t bfs_distance_to_goal(GridNav grid) {
  const int32_t n = grid.size();
  std::vector<int32_t> distance(size_t(n) * n, -1);
  std::deque<std::pair<int32_t, int32_t>> frontier;
  const GridConfig& config = grid.config();
  distance[size_t(config.start_x) * n + config.start_y] = 0;
  frontier.push_back({config.start_x, config.start_y});
  while (!frontier.empty()) {
    const auto [x, y] = frontier.front();
    frontier.pop_front();
    if (x == config.goal_x && y == config.goal_y) return distance[size_t(x) * n + y];
    for (int action = 0; action < grid.action_count(); ++action) {
      EXPECT_TRUE(grid.place(x, y).ok());
      grid.step(action);
      int32_t& seen = distance[size_t(grid.x()) * n + grid.y()];
      if (seen < 0) {
        seen = distance[size_t(x) * n + y] + 1;
        frontier.push_back({grid.x(), grid.y()});
      }
    }
  }
  return -1;
}

TEST(GridConfig, PaperLayout) {
  const GridConfig config = GridConfig::paper(30);
  EXPECT_EQ(config.size, 30);
  EXPECT_EQ(config.start_x, 0);
  EXPECT_EQ(config.start_y, 0);
  EXPECT_EQ(config.goal_x, 28);
  EXPECT_EQ(config.goal_y, 29);
  GridConfig defaults;
  const GridConfig five = GridConfig::paper(5);
  EXPECT_EQ(defaults.goal_x, five.goal_x);
  EXPECT_EQ(defaults.goal_y, five.goal_y);
}

TEST(GridConfig, AcceptsEverySizeFromTwoToAThousand) {
  for (int32_t n = GridConfig::kMinSize; n <= GridConfig::kMaxSize; ++n) {
    EXPECT_TRUE(GridConfig::paper(n).validate().ok()) << n;
  }
}

TEST(GridConfig, RejectsSizesOutsideTheLimitNamingIt) {
  for (int32_t n : {-5, 0, 1, 1001, 5000}) {
    GridConfig config = GridConfig::paper(n);
    if (n < 2) config = GridConfig{n, 0, 0, 0, 0};
    const Status status = config.validate();
    EXPECT_EQ(status.code(), StatusCode::kOutOfRange) << n;
    EXPECT_NE(std::string(status.message()).find("2..1000"), std::string::npos) << status.message();
  }
}

TEST(GridConfig, RejectsStartOrGoalOutsideOrEqual) {
  GridConfig config = GridConfig::paper(5);
  config.start_x = 5;
  EXPECT_EQ(config.validate().code(), StatusCode::kOutOfRange);
  config = GridConfig::paper(5);
  config.start_y = -1;
  EXPECT_EQ(config.validate().code(), StatusCode::kOutOfRange);
  config = GridConfig::paper(5);
  config.goal_y = 5;
  EXPECT_EQ(config.validate().code(), StatusCode::kOutOfRange);
  config = GridConfig::paper(5);
  config.goal_x = -1;
  EXPECT_EQ(config.validate().code(), StatusCode::kOutOfRange);
  config = GridConfig::paper(5);
  config.goal_x = 0;
  config.goal_y = 0;
  const Status same = config.validate();
  EXPECT_EQ(same.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(same.message()).find("same cell"), std::string::npos);
}

TEST(GridNav, CreateLeavesTheTargetUntouchedOnError) {
  GridNav grid = make_paper_grid(7);
  ASSERT_TRUE(grid.place(2, 3).ok());
  EXPECT_FALSE(GridNav::create(GridConfig::paper(1), &grid).ok());
  EXPECT_EQ(grid.size(), 7);
  EXPECT_EQ(grid.x(), 2);
  EXPECT_EQ(grid.y(), 3);
  EXPECT_EQ(GridNav::create(GridConfig::paper(5), nullptr).code(), StatusCode::kInvalidArgument);
}

TEST(GridNav, NumbersCellsUpEachColumn) {
  const GridNav five = make_paper_grid(5);
  EXPECT_EQ(five.cell_number(0, 0), 1);
  EXPECT_EQ(five.cell_number(0, 4), 5);
  EXPECT_EQ(five.cell_number(1, 0), 6);
  EXPECT_EQ(five.cell_number(4, 4), 25);
  // The paper's goals.
  EXPECT_EQ(five.cell_number(3, 4), 20);
  EXPECT_EQ(make_paper_grid(15).cell_number(13, 14), 210);
  EXPECT_EQ(make_paper_grid(30).cell_number(28, 29), 870);
  EXPECT_EQ(make_paper_grid(1000).cell_number(999, 999), 1000000);
}

TEST(GridNav, CellPositionInvertsTheNumbering) {
  const GridNav grid = make_paper_grid(30);
  std::vector<bool> seen(901, false);
  for (int32_t x = 0; x < 30; ++x) {
    for (int32_t y = 0; y < 30; ++y) {
      const int32_t number = grid.cell_number(x, y);
      ASSERT_GE(number, 1);
      ASSERT_LE(number, 900);
      EXPECT_FALSE(seen[number]) << number;
      seen[number] = true;
      int32_t back_x = -1, back_y = -1;
      ASSERT_TRUE(grid.cell_position(number, &back_x, &back_y).ok());
      EXPECT_EQ(back_x, x);
      EXPECT_EQ(back_y, y);
    }
  }
  int32_t x, y;
  EXPECT_EQ(grid.cell_position(0, &x, &y).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(grid.cell_position(901, &x, &y).code(), StatusCode::kOutOfRange);
}

TEST(GridNav, ResetGoesToTheStart) {
  GridNav grid = make_paper_grid(5);
  EXPECT_EQ(grid.x(), 0);
  EXPECT_EQ(grid.y(), 0);
  EXPECT_EQ(grid.state_id(), 1);
  grid.step(kActionRight);
  grid.step(kActionForward);
  EXPECT_EQ(grid.state_id(), grid.cell_number(1, 1));
  grid.reset();
  EXPECT_EQ(grid.state_id(), 1);
  EXPECT_FALSE(grid.at_goal());
}

TEST(GridNav, ActionsMoveAsTheReferenceSays) {
  GridNav grid = make_paper_grid(5);
  ASSERT_TRUE(grid.place(2, 2).ok());
  const struct {
    int action;
    int32_t dx, dy;
  } moves[] = {
      {kActionLeft, -1, 0}, {kActionRight, 1, 0}, {kActionForward, 0, 1}, {kActionBack, 0, -1}};
  for (const auto& move : moves) {
    ASSERT_TRUE(grid.place(2, 2).ok());
    const StepResult result = grid.step(move.action);
    EXPECT_EQ(grid.x(), 2 + move.dx) << move.action;
    EXPECT_EQ(grid.y(), 2 + move.dy) << move.action;
    EXPECT_EQ(result.reward, 0.0f);
    EXPECT_FALSE(result.terminal);
  }
  EXPECT_EQ(kActionLeft, 0);
  EXPECT_EQ(kActionRight, 1);
  EXPECT_EQ(kActionForward, 2);
  EXPECT_EQ(kActionBack, 3);
}

TEST(GridNav, ShortestRouteIsTwoNMinusThreeForEveryNUpToSixty) {
  for (int32_t n = 2; n <= 60; ++n) {
    const GridNav grid = make_paper_grid(n);
    EXPECT_EQ(bfs_distance_to_goal(grid), 2 * n - 3) << n;
    EXPECT_EQ(grid.shortest_route_length(), 2 * n - 3) << n;
  }
}

TEST(GridNav, ShortestRouteMatchesBfsForOtherLayouts) {
  const GridConfig layouts[] = {{6, 5, 5, 0, 0}, {6, 3, 2, 1, 4}, {9, 0, 8, 8, 0}, {2, 1, 1, 0, 1}};
  for (const GridConfig& config : layouts) {
    GridNav grid;
    ASSERT_TRUE(GridNav::create(config, &grid).ok());
    EXPECT_EQ(bfs_distance_to_goal(grid), grid.shortest_route_length());
  }
}

// Every cell and every action of a 7x7 grid against the rules written out independently.
TEST(GridNav, RewardsAndTerminalsOfEveryTransition) {
  GridNav grid = make_paper_grid(7);
  const int32_t n = 7;
  const int32_t dx[] = {-1, 1, 0, 0};
  const int32_t dy[] = {0, 0, 1, -1};
  for (int32_t x = 0; x < n; ++x) {
    for (int32_t y = 0; y < n; ++y) {
      for (int action = 0; action < 4; ++action) {
        ASSERT_TRUE(grid.place(x, y).ok());
        const StepResult result = grid.step(action);
        const int32_t tx = x + dx[action], ty = y + dy[action];
        const bool off = tx < 0 || ty < 0 || tx >= n || ty >= n;
        if (off) {
          EXPECT_EQ(result.reward, -1.0f);
          EXPECT_FALSE(result.terminal);
          EXPECT_EQ(grid.x(), x);
          EXPECT_EQ(grid.y(), y);
        } else {
          const bool goal = tx == 5 && ty == 6;
          EXPECT_EQ(result.reward, goal ? 1.0f : 0.0f);
          EXPECT_EQ(result.terminal, goal);
          EXPECT_EQ(grid.x(), tx);
          EXPECT_EQ(grid.y(), ty);
          EXPECT_EQ(grid.at_goal(), goal);
        }
      }
    }
  }
}

TEST(GridNav, OffGridMovesRepeatedlyPenaliseAndNeverEndTheEpisode) {
  GridNav grid = make_paper_grid(5);
  for (int i = 0; i < 10; ++i) {
    const StepResult left = grid.step(kActionLeft);
    const StepResult back = grid.step(kActionBack);
    EXPECT_EQ(left.reward, -1.0f);
    EXPECT_EQ(back.reward, -1.0f);
    EXPECT_FALSE(left.terminal || back.terminal);
    EXPECT_EQ(grid.state_id(), 1);
  }
}

TEST(GridNav, UnknownActionIsPenalisedLikeAMoveOffTheGrid) {
  GridNav grid = make_paper_grid(5);
  ASSERT_TRUE(grid.place(2, 2).ok());
  for (int action : {-1, 4, 100}) {
    const StepResult result = grid.step(action);
    EXPECT_EQ(result.reward, -1.0f);
    EXPECT_FALSE(result.terminal);
    EXPECT_EQ(grid.x(), 2);
    EXPECT_EQ(grid.y(), 2);
  }
}

TEST(GridNav, PlaceRejectsCellsOutsideTheGrid) {
  GridNav grid = make_paper_grid(5);
  EXPECT_EQ(grid.place(5, 0).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(grid.place(0, -1).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(grid.state_id(), 1);
}

TEST(GridNav, SaveAndRestoreStateRoundTripEveryCell) {
  GridNav grid = make_paper_grid(6);
  GridNav other = make_paper_grid(6);
  for (int32_t x = 0; x < 6; ++x) {
    for (int32_t y = 0; y < 6; ++y) {
      ASSERT_TRUE(grid.place(x, y).ok());
      const Status status = other.restore_state(grid.save_state());
      ASSERT_TRUE(status.ok()) << status.message();
      EXPECT_EQ(other.x(), x);
      EXPECT_EQ(other.y(), y);
    }
  }
  EXPECT_EQ(other.restore_state(0).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(other.restore_state(37).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(other.restore_state(int64_t{1} << 40).code(), StatusCode::kOutOfRange);
}

TEST(GridNav, ObservesTheRenderedCellNumberThroughTheInterface) {
  GridNav grid = make_paper_grid(15);
  Environment& environment = grid;
  EXPECT_EQ(environment.action_count(), 4);
  environment.step(kActionRight);
  environment.step(kActionForward);
  std::vector<uint8_t> observed(kFrameBytes, 7), expected(kFrameBytes, 9);
  environment.observe(observed.data());
  render_cell_number(static_cast<uint32_t>(grid.cell_number(1, 1)), expected.data());
  EXPECT_EQ(environment.state_id(), 17);
  EXPECT_EQ(observed, expected);
}

}  // namespace
}  // namespace rls

namespace rls {
namespace {

// With a frame cache every observation is the renderer's frame for the cell, byte for byte,
// whether the cell is seen for the first time or again (visiting every cell twice, in two
// orders), the cache lives in the planned block, and a second bind is refused.
TEST(GridNav, FrameCacheGivesTheRenderedFramesAndStaysInItsPlan) {
  GridNav grid;
  ASSERT_TRUE(GridNav::create(GridConfig::paper(4), &grid).ok());
  Plan plan;
  GridNav::plan_frame_cache(grid.config(), plan);
  ASSERT_TRUE(plan.status().ok());
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  const uintptr_t raw = reinterpret_cast<uintptr_t>(region.data());
  Arena arena(region.data() + (((raw + 63) & ~uintptr_t{63}) - raw), plan.total_bytes());
  const Status bound = grid.bind_frame_cache(arena);
  ASSERT_TRUE(bound.ok()) << bound.message();
  EXPECT_EQ(arena.high_water(), plan.total_bytes());
  std::vector<uint8_t> want(kFrameBytes), got(kFrameBytes, 0x5A);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < grid.cell_count(); ++i) {
      const int cell = pass == 0 ? i : grid.cell_count() - 1 - i;
      ASSERT_TRUE(grid.place(cell / 4, cell % 4).ok());
      render_cell_number(static_cast<uint32_t>(grid.state_id()), want.data());
      grid.observe(got.data());
      ASSERT_EQ(std::memcmp(got.data(), want.data(), kFrameBytes), 0)
          << "cell " << grid.state_id() << " pass " << pass;
    }
  }
  EXPECT_EQ(grid.bind_frame_cache(arena).code(), StatusCode::kFailedPrecondition);
}

// The frame cache carves what its plan lists (names, sizes, alignments, offsets, total), for a
// grid that is not the default 5x5 one: the plan reads the config, the bind the grid's own size.
TEST(GridNav, FrameCacheBindCarvesItsPlan) {
  for (const int32_t n : {2, 7, 15}) {
    SCOPED_TRACE(n);
    GridNav grid;
    ASSERT_TRUE(GridNav::create(GridConfig::paper(n), &grid).ok());
    Plan plan;
    GridNav::plan_frame_cache(grid.config(), plan);
    EXPECT_EQ(plan.block_count(), 2);
    test_util::expect_bind_carves_plan(plan,
                                       [&](Arena& arena) { return grid.bind_frame_cache(arena); });
  }
}

}  // namespace
}  // namespace rls
