// The top-down Maze on NavMaps: rectangular maps, the example as a built-in map, and its teacher
// against a queue BFS on rectangles (tests/env/maze_test.cc covers the square layouts).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "env/builtin_maps.h"
#include "env/digit_renderer.h"
#include "env/maze.h"
#include "env/maze_teacher.h"
#include "runtime/rng.h"
#include "tests/env/nav_test_maps.h"

namespace rls {
namespace {

using test_maps::parse_or_die;

// The 4 x 3 map of nav_map_test.cc: walls (0,2), (1,1), (3,0); start (0,0); goal (3,2).
constexpr const char* kHand = "#..G\n.#..\n>..#\n";

TEST(MazeOnNavMap, NumbersTheCellsOfARectangleByColumnHeight) {
  Maze maze;
  ASSERT_TRUE(Maze::create(parse_or_die(kHand), &maze).ok());
  EXPECT_EQ(maze.width(), 4);
  EXPECT_EQ(maze.height(), 3);
  EXPECT_EQ(maze.cell_count(), 12);
  EXPECT_EQ(maze.free_cell_count(), 9);
  EXPECT_EQ(maze.state_id(), 1);  // (0 + 1) + 0 * 3
  EXPECT_EQ(maze.cell_number(3, 2), 12);
  EXPECT_EQ(maze.cell_number(1, 1), 5);
  for (int32_t number = 1; number <= 12; ++number) {
    int32_t x = -1, y = -1;
    ASSERT_TRUE(maze.cell_position(number, &x, &y).ok());
    EXPECT_EQ(x, (number - 1) / 3);
    EXPECT_EQ(y, (number - 1) % 3);
    const bool wall = number == 3 || number == 5 || number == 10;  // (0,2) (1,1) (3,0)
    EXPECT_EQ(maze.wall(x, y), wall) << number;
    EXPECT_EQ(maze.restore_state(number).ok(), !wall) << number;
  }
  int32_t x = 0, y = 0;
  EXPECT_FALSE(maze.cell_position(0, &x, &y).ok());
  EXPECT_FALSE(maze.cell_position(13, &x, &y).ok());
  EXPECT_FALSE(maze.restore_state(13).ok());
  // Sides by hand: (0,0) has the edge on its left and below; (3,2) on its right and above.
  EXPECT_EQ(maze.blocked_sides(0, 0), (1u << kActionLeft) | (1u << kActionBack));
  EXPECT_EQ(maze.blocked_sides(3, 2), (1u << kActionRight) | (1u << kActionForward));
  // (2,1): (1,1) is a wall on its left, the rest free.
  EXPECT_EQ(maze.blocked_sides(2, 1), 1u << kActionLeft);
}

TEST(MazeOnNavMap, WalksTheHandRouteOfTheRectangle) {
  Maze maze;
  ASSERT_TRUE(Maze::create(parse_or_die(kHand), &maze).ok());
  const struct {
    int action;
    float reward;
    int32_t x, y;
  } walk[] = {{kActionLeft, -1, 0, 0},    {kActionBack, -1, 0, 0}, {kActionRight, 0, 1, 0},
              {kActionForward, -1, 1, 0}, {kActionRight, 0, 2, 0}, {kActionRight, -1, 2, 0},
              {kActionForward, 0, 2, 1},  {kActionRight, 0, 3, 1}, {kActionForward, 1, 3, 2}};
  for (const auto& step : walk) {
    const StepResult result = maze.step(step.action);
    EXPECT_EQ(result.reward, step.reward);
    EXPECT_EQ(result.terminal, step.reward > 0);
    EXPECT_EQ(maze.x(), step.x);
    EXPECT_EQ(maze.y(), step.y);
  }
  // The observation is the cell's number with its bands.
  ASSERT_TRUE(maze.place(2, 1).ok());
  std::vector<uint8_t> got(kFrameBytes);
  std::vector<uint8_t> want(kFrameBytes);
  maze.observe(got.data());
  render_cell_number(8, want.data());  // (1 + 1) + 2 * 3
  draw_maze_wall_bands(1u << kActionLeft, want.data());
  EXPECT_EQ(got, want);
}

TEST(MazeOnNavMap, RefusesMapsWithoutDistinctFloorStartAndGoal) {
  const NavMap good = parse_or_die(kHand);
  std::vector<NavMap> bad(5, good);
  bad[0].start_x = 1, bad[0].start_y = 1;  // a wall
  bad[1].goal_x = 3, bad[1].goal_y = 0;    // a wall
  bad[2].goal_x = 0, bad[2].goal_y = 0;    // the start
  bad[3].width = 1;
  bad[4].height = 65;
  Maze maze;
  for (size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(Maze::create(bad[i], &maze).ok()) << i;
    EXPECT_EQ(maze.width(), 5) << i;  // still the default example
  }
}

TEST(MazeOnNavMap, TheBuiltinExampleIsTheExampleMaze) {
  const Maze example;
  const NavMap map = parse_or_die(find_builtin_map("example")->text);
  EXPECT_EQ(map.width, example.width());
  EXPECT_EQ(map.height, example.height());
  EXPECT_EQ(map.start_x, example.start_x());
  EXPECT_EQ(map.start_y, example.start_y());
  EXPECT_EQ(map.goal_x, example.goal_x());
  EXPECT_EQ(map.goal_y, example.goal_y());
  EXPECT_EQ(std::memcmp(map.walls, example.map().walls, sizeof map.walls), 0);
}

TEST(MazeOnNavMap, TheTeacherIsShortestOnRandomRectangles) {
  Rng rng(99, 1);
  int checked = 0;
  for (int trial = 0; checked < 100 && trial < 1000; ++trial) {
    const NavMap map = test_maps::random_nav_map(rng, 2, 30, 30);
    if (test_maps::reference_floor_distance(map) < 0) continue;
    Maze maze;
    ASSERT_TRUE(Maze::create(map, &maze).ok());
    Plan plan;
    MazeTeacher::plan(maze, plan);
    std::vector<uint8_t> region(plan.total_bytes() + 64);
    const uintptr_t base = reinterpret_cast<uintptr_t>(region.data());
    Arena arena(region.data() + (64 - base % 64) % 64, plan.total_bytes());
    MazeTeacher teacher;
    ASSERT_TRUE(teacher.bind(maze, arena).ok());
    // Moves are reversible, so the distance to the goal is the BFS distance from it.
    const auto from_goal = test_maps::cell_distances(map, map.goal_x, map.goal_y);
    for (int32_t x = 0; x < map.width; ++x) {
      for (int32_t y = 0; y < map.height; ++y) {
        const int32_t d = test_maps::is_wall(map, x, y) ? -1 : from_goal[x][y];
        ASSERT_EQ(teacher.distance(x, y), d) << trial << ": " << x << "," << y;
        if (d <= 0) continue;
        ASSERT_TRUE(maze.place(x, y).ok());
        maze.step(teacher.action(x, y));
        ASSERT_EQ(from_goal[maze.x()][maze.y()], d - 1) << trial << ": " << x << "," << y;
      }
    }
    EXPECT_EQ(teacher.route_length(), test_maps::reference_floor_distance(map));
    ++checked;
  }
  EXPECT_EQ(checked, 100);
}

}  // namespace
}  // namespace rls
