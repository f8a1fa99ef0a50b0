#include "env/grid_teacher.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "runtime/host/heap_guard.h"

namespace rls {
namespace {

GridNav make_grid(const GridConfig& config) {
  GridNav grid;
  const Status status = GridNav::create(config, &grid);
  EXPECT_TRUE(status.ok()) << status.message();
  return grid;
}

TEST(Teacher, FollowsThePapersStaircaseOnFiveByFive) {
  GridNav grid = make_grid(GridConfig::paper(5));
  const int expected[] = {kActionRight, kActionForward, kActionRight,  kActionForward,
                          kActionRight, kActionForward, kActionForward};
  for (int action : expected) {
    EXPECT_EQ(teacher_action(grid.x(), grid.y(), 3, 4), action);
    grid.step(action);
  }
  EXPECT_TRUE(grid.at_goal());
  EXPECT_EQ(teacher_action(3, 4, 3, 4), kTeacherAtGoal);
}

TEST(Teacher, ReachesTheGoalInTwoNMinusThreeStepsWithRewardsZeroThenOne) {
  for (int32_t n = 2; n <= 60; ++n) {
    GridNav grid = make_grid(GridConfig::paper(n));
    std::vector<float> rewards;
    bool terminal = false;
    while (!terminal && rewards.size() < size_t(4 * n)) {
      const int action = teacher_action(grid.x(), grid.y(), n - 2, n - 1);
      ASSERT_GE(action, 0);
      const StepResult result = grid.step(action);
      rewards.push_back(result.reward);
      terminal = result.terminal;
    }
    ASSERT_TRUE(terminal) << n;
    ASSERT_EQ(rewards.size(), size_t(2 * n - 3)) << n;
    for (size_t i = 0; i + 1 < rewards.size(); ++i)
      EXPECT_EQ(rewards[i], 0.0f) << n << " " << i;
    EXPECT_EQ(rewards.back(), 1.0f) << n;
  }
}

// Goals left of or below the agent, from every start, on a grid with every pair of cells.
TEST(Teacher, ReachesAnyGoalFromAnyStartAlongAShortestRoute) {
  const int32_t n = 6;
  for (int32_t start = 0; start < n * n; ++start) {
    for (int32_t goal = 0; goal < n * n; ++goal) {
      if (start == goal) continue;
      const GridConfig config{n, start / n, start % n, goal / n, goal % n};
      GridNav grid = make_grid(config);
      int32_t steps = 0;
      bool terminal = false;
      while (!terminal && steps <= 4 * n) {
        const StepResult result =
            grid.step(teacher_action(grid.x(), grid.y(), config.goal_x, config.goal_y));
        EXPECT_GE(result.reward, 0.0f);
        terminal = result.terminal;
        ++steps;
      }
      EXPECT_TRUE(terminal);
      EXPECT_EQ(steps, grid.shortest_route_length()) << start << " -> " << goal;
    }
  }
}

TEST(Demonstrations, FiveEpisodesHoldFiveTimesTheRouteGoalExcluded) {
  for (int32_t n : {5, 15, 30}) {
    GridNav grid = make_grid(GridConfig::paper(n));
    const int32_t route = 2 * n - 3;
    ASSERT_EQ(demonstration_pair_count(grid, 5), 5 * route);
    std::vector<uint8_t> frames(size_t(5 * route) * kFrameBytes);
    std::vector<int32_t> actions(5 * route, -7);
    int32_t count = -1;
    const Status status =
        collect_demonstrations(grid, 5, frames.data(), actions.data(), 5 * route, &count);
    ASSERT_TRUE(status.ok()) << status.message();
    ASSERT_EQ(count, 5 * route) << n;

    // Replay the teacher independently: each pair is the state before the action.
    std::vector<uint8_t> expected(kFrameBytes), goal_frame(kFrameBytes);
    render_cell_number(static_cast<uint32_t>(grid.cell_number(n - 2, n - 1)), goal_frame.data());
    for (int32_t episode = 0; episode < 5; ++episode) {
      GridNav replay = make_grid(GridConfig::paper(n));
      for (int32_t step = 0; step < route; ++step) {
        const int32_t i = episode * route + step;
        const uint8_t* frame = frames.data() + size_t(i) * kFrameBytes;
        render_cell_number(static_cast<uint32_t>(replay.state_id()), expected.data());
        EXPECT_EQ(std::memcmp(frame, expected.data(), kFrameBytes), 0) << n << " pair " << i;
        EXPECT_NE(std::memcmp(frame, goal_frame.data(), kFrameBytes), 0) << n << " pair " << i;
        EXPECT_EQ(actions[i], teacher_action(replay.x(), replay.y(), n - 2, n - 1));
        replay.step(actions[i]);
      }
      EXPECT_TRUE(replay.at_goal());
    }
    EXPECT_EQ(grid.state_id(), 1) << "left at the start";
  }
}

TEST(Demonstrations, TooLittleCapacityIsAnErrorWithBothNumbers) {
  GridNav grid = make_grid(GridConfig::paper(15));
  std::vector<uint8_t> frames(size_t(134) * kFrameBytes, 0xAB);
  std::vector<int32_t> actions(134, -7);
  int32_t count = -1;
  const Status status = collect_demonstrations(grid, 5, frames.data(), actions.data(), 134, &count);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  const std::string message = status.message();
  EXPECT_NE(message.find("135"), std::string::npos) << message;
  EXPECT_NE(message.find("134"), std::string::npos) << message;
  EXPECT_EQ(count, 0);
  EXPECT_EQ(frames[0], 0xAB) << "nothing written";
  EXPECT_EQ(actions[0], -7);
}

TEST(Demonstrations, ZeroEpisodesAreEmptyAndNegativeAreRejected) {
  GridNav grid = make_grid(GridConfig::paper(5));
  int32_t count = -1;
  EXPECT_TRUE(collect_demonstrations(grid, 0, nullptr, nullptr, 0, &count).ok());
  EXPECT_EQ(count, 0);
  EXPECT_EQ(demonstration_pair_count(grid, 0), 0);
  EXPECT_EQ(collect_demonstrations(grid, -1, nullptr, nullptr, 0, &count).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(collect_demonstrations(grid, 1, nullptr, nullptr, 7, &count).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(collect_demonstrations(grid, 1, nullptr, nullptr, 7, nullptr).code(),
            StatusCode::kInvalidArgument);
}

TEST(Demonstrations, CountQueryDoesNotOverflow) {
  const GridNav grid = make_grid(GridConfig::paper(1000));
  EXPECT_EQ(demonstration_pair_count(grid, 2000000000), int64_t{2000000000} * 1997);
}

TEST(Demonstrations, CollectingAllocatesNothing) {
  GridNav grid = make_grid(GridConfig::paper(5));
  std::vector<uint8_t> frames(size_t(35) * kFrameBytes);
  std::vector<int32_t> actions(35);
  int32_t count = 0;
  const uint64_t before = heap_guard::allocation_count();
  const Status status = collect_demonstrations(grid, 5, frames.data(), actions.data(), 35, &count);
  EXPECT_EQ(heap_guard::allocation_count(), before);
  EXPECT_TRUE(status.ok());
}

}  // namespace
}  // namespace rls
