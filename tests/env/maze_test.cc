#include "env/maze.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "env/maze_teacher.h"
#include "env/teacher_policy.h"
#include "runtime/arena.h"
#include "runtime/host/heap_guard.h"
#include "runtime/plan.h"

namespace rls {
namespace {

Maze make_maze(int32_t size, const char* layout) {
  Maze maze;
  const Status status = Maze::create(MazeConfig{size, layout}, &maze);
  EXPECT_TRUE(status.ok()) << status.message();
  return maze;
}

// Breadth-first search with a queue over the maze's own transitions (place, then step), from
// (x, y) to the goal: the reference the teacher's ring-by-ring search is held against. -1 when
// the goal cannot be reached.
int32_t bfs_moves_to_goal(Maze maze, int32_t from_x, int32_t from_y) {
  const int32_t n = maze.size();
  std::vector<int32_t> distance(size_t(n) * n, -1);
  std::deque<std::pair<int32_t, int32_t>> frontier;
  distance[size_t(from_x) * n + from_y] = 0;
  frontier.push_back({from_x, from_y});
  while (!frontier.empty()) {
    const auto [x, y] = frontier.front();
    frontier.pop_front();
    if (x == maze.goal_x() && y == maze.goal_y()) return distance[size_t(x) * n + y];
    for (int action = 0; action < maze.action_count(); ++action) {
      EXPECT_TRUE(maze.place(x, y).ok());
      maze.step(action);
      int32_t& seen = distance[size_t(maze.x()) * n + maze.y()];
      if (seen < 0) {
        seen = distance[size_t(x) * n + y] + 1;
        frontier.push_back({maze.x(), maze.y()});
      }
    }
  }
  return -1;
}

// A teacher in its own exactly-planned region.
struct BoundTeacher {
  explicit BoundTeacher(const Maze& maze) {
    MazeTeacher::plan(maze, plan);
    region.resize(plan.total_bytes() + 64);
    const uintptr_t base = reinterpret_cast<uintptr_t>(region.data());
    arena = Arena(region.data() + ((64 - base % 64) % 64), plan.total_bytes());
    status = teacher.bind(maze, arena);
  }
  Plan plan;
  std::vector<uint8_t> region;
  Arena arena;
  MazeTeacher teacher;
  Status status;
};

TEST(MazeConfig, TheExampleIsTheDefaultMaze) {
  ASSERT_TRUE(MazeConfig::example().validate().ok());
  const Maze maze;
  EXPECT_EQ(maze.size(), 5);
  EXPECT_EQ(maze.start_x(), 0);
  EXPECT_EQ(maze.start_y(), 0);
  EXPECT_EQ(maze.goal_x(), 3);
  EXPECT_EQ(maze.goal_y(), 4);
  EXPECT_EQ(maze.x(), 0);
  EXPECT_EQ(maze.y(), 0);
  // The layout's '#'s, read with the top row as y = 4.
  const int32_t walls[][2] = {{1, 3}, {2, 3}, {3, 3}, {3, 2}, {0, 1}, {1, 1}, {3, 1}};
  int32_t count = 0;
  for (int32_t x = 0; x < 5; ++x) {
    for (int32_t y = 0; y < 5; ++y) {
      bool expected = false;
      for (const auto& wall : walls)
        expected = expected || (wall[0] == x && wall[1] == y);
      EXPECT_EQ(maze.wall(x, y), expected) << x << "," << y;
      count += expected ? 1 : 0;
    }
  }
  EXPECT_EQ(count, 7);
  EXPECT_EQ(maze.free_cell_count(), 18);
  EXPECT_FALSE(maze.wall(-1, 0));
  EXPECT_TRUE(maze.blocked(-1, 0));
  EXPECT_TRUE(maze.blocked(5, 0));
}

TEST(MazeConfig, RejectsBadLayoutsNamingTheProblem) {
  struct Case {
    int32_t size;
    const char* layout;
    StatusCode code;
    const char* message;
  };
  const Case cases[] = {
      {1, "S", StatusCode::kOutOfRange, "size 1 outside 2..32"},
      {33, "S", StatusCode::kOutOfRange, "size 33 outside 2..32"},
      {2, nullptr, StatusCode::kInvalidArgument, "no layout"},
      {3, "S..G", StatusCode::kInvalidArgument, "layout has 4 characters, a 3x3 maze needs 9"},
      {2, "S..G.", StatusCode::kInvalidArgument, "longer than the 4 characters"},
      {2, "S.xG", StatusCode::kInvalidArgument, "character 2 of the layout (row 1, column 0)"},
      {2, "S..#", StatusCode::kInvalidArgument, "1 starts (S) and 0 goals (G)"},
      {2, "SS.G", StatusCode::kInvalidArgument, "2 starts (S) and 1 goals (G)"},
      {2, "SGG.", StatusCode::kInvalidArgument, "1 starts (S) and 2 goals (G)"},
  };
  for (const Case& c : cases) {
    const Status status = MazeConfig{c.size, c.layout}.validate();
    EXPECT_EQ(status.code(), c.code) << c.message;
    EXPECT_NE(std::string(status.message()).find(c.message), std::string::npos) << status.message();
    // create() leaves the maze it was given as it was.
    Maze maze;
    EXPECT_FALSE(Maze::create(MazeConfig{c.size, c.layout}, &maze).ok());
    EXPECT_EQ(maze.size(), 5);
    EXPECT_TRUE(maze.wall(1, 3));
  }
}

TEST(Maze, WallsAndEdgesBlockMovesWithMinusOneAndTheAgentStays) {
  Maze maze;
  // (0,0): FORWARD is the wall (0,1); LEFT and BACK leave the maze.
  for (int action : {int{kActionForward}, int{kActionLeft}, int{kActionBack}, 7, -1}) {
    const StepResult result = maze.step(action);
    EXPECT_EQ(result.reward, -1.0f) << action;
    EXPECT_FALSE(result.terminal);
    EXPECT_EQ(maze.x(), 0);
    EXPECT_EQ(maze.y(), 0);
  }
  ASSERT_TRUE(maze.place(2, 2).ok());
  for (int action : {int{kActionRight}, int{kActionForward}}) {  // the walls (3,2) and (2,3)
    EXPECT_EQ(maze.step(action).reward, -1.0f);
    EXPECT_EQ(maze.x(), 2);
    EXPECT_EQ(maze.y(), 2);
  }
  const StepResult left = maze.step(kActionLeft);
  EXPECT_EQ(left.reward, 0.0f);
  EXPECT_FALSE(left.terminal);
  EXPECT_EQ(maze.x(), 1);
  EXPECT_EQ(maze.y(), 2);
  // Into the goal from beside it.
  ASSERT_TRUE(maze.place(4, 4).ok());
  const StepResult goal = maze.step(kActionLeft);
  EXPECT_EQ(goal.reward, 1.0f);
  EXPECT_TRUE(goal.terminal);
  EXPECT_TRUE(maze.at_goal());
  maze.reset();
  EXPECT_EQ(maze.x(), 0);
  EXPECT_EQ(maze.y(), 0);
}

TEST(Maze, NumbersCellsAsTheGridDoesAndRestoresOnlyFreeCells) {
  Maze maze;
  EXPECT_EQ(maze.state_id(), 1);
  EXPECT_EQ(maze.cell_number(3, 4), 20);  // the paper's 5x5 goal cell
  for (int32_t x = 0; x < 5; ++x) {
    for (int32_t y = 0; y < 5; ++y) {
      const int32_t number = (y + 1) + x * 5;
      int32_t back_x = -1;
      int32_t back_y = -1;
      ASSERT_TRUE(maze.cell_position(number, &back_x, &back_y).ok());
      EXPECT_EQ(back_x, x);
      EXPECT_EQ(back_y, y);
      const Status placed = maze.place(x, y);
      const Status restored = maze.restore_state(number);
      EXPECT_EQ(placed.ok(), !maze.wall(x, y)) << x << "," << y;
      EXPECT_EQ(restored.ok(), !maze.wall(x, y)) << x << "," << y;
      if (!maze.wall(x, y)) {
        EXPECT_EQ(maze.save_state(), number);
      } else {
        EXPECT_NE(std::string(restored.message()).find("is a wall"), std::string::npos);
      }
    }
  }
  EXPECT_EQ(maze.restore_state(0).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(maze.restore_state(26).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(maze.place(5, 0).code(), StatusCode::kOutOfRange);
}

TEST(Maze, BlockedSidesAreTheMovesThatFail) {
  Maze maze;
  // Hand-read from the example: bit 0 LEFT, 1 RIGHT, 2 FORWARD, 3 BACK.
  EXPECT_EQ(maze.blocked_sides(0, 0), 0b1101);  // edge, -, wall (0,1), edge
  EXPECT_EQ(maze.blocked_sides(2, 2), 0b0110);  // -, wall (3,2), wall (2,3), -
  EXPECT_EQ(maze.blocked_sides(4, 4), 0b0110);  // -, edge, edge, -
  EXPECT_EQ(maze.blocked_sides(2, 1), 0b0011);  // walls (1,1) and (3,1)
  // And against the moves themselves, everywhere.
  for (int32_t x = 0; x < 5; ++x) {
    for (int32_t y = 0; y < 5; ++y) {
      if (maze.wall(x, y)) continue;
      for (int action = 0; action < 4; ++action) {
        ASSERT_TRUE(maze.place(x, y).ok());
        const bool failed = maze.step(action).reward < 0;
        EXPECT_EQ(failed, (maze.blocked_sides(x, y) >> action & 1) != 0) << x << y << action;
      }
    }
  }
}

TEST(Maze, ObservesTheCellNumberWithGreyBandsOnBlockedSides) {
  Maze maze;
  std::vector<uint8_t> frame(kFrameBytes);
  std::vector<uint8_t> digits(kFrameBytes);
  for (int32_t x = 0; x < 5; ++x) {
    for (int32_t y = 0; y < 5; ++y) {
      if (maze.wall(x, y)) continue;
      ASSERT_TRUE(maze.place(x, y).ok());
      maze.observe(frame.data());
      render_cell_number(static_cast<uint32_t>(maze.cell_number(x, y)), digits.data());
      const int sides = maze.blocked_sides(x, y);
      for (int row = 0; row < kFrameSide; ++row) {
        for (int column = 0; column < kFrameSide; ++column) {
          const bool band = ((sides & 1) && column < 4) || ((sides & 2) && column >= 80) ||
                            ((sides & 4) && row < 4) || ((sides & 8) && row >= 80);
          const uint8_t digit = digits[size_t(row) * kFrameSide + column];
          const uint8_t expected = band && digit > 128 ? 128 : digit;
          ASSERT_EQ(frame[size_t(row) * kFrameSide + column], expected)
              << x << "," << y << " pixel " << row << "," << column;
        }
      }
    }
  }
  // (0,0): the top (FORWARD), left and bottom bands are grey on the white paper; the right edge
  // stays white.
  maze.reset();
  maze.observe(frame.data());
  EXPECT_EQ(frame[0 * kFrameSide + 42], 128);
  EXPECT_EQ(frame[83 * kFrameSide + 42], 128);
  EXPECT_EQ(frame[70 * kFrameSide + 0], 128);
  EXPECT_EQ(frame[70 * kFrameSide + 83], 255);
}

TEST(MazeTeacher, WalksTheHandCountedNineMovesOfTheExample) {
  Maze maze;
  BoundTeacher bound(maze);
  ASSERT_TRUE(bound.status.ok()) << bound.status.message();
  EXPECT_EQ(bound.arena.high_water(), bound.plan.total_bytes());
  // The open grid's route is 7 (Manhattan); the walls force the 9 along x = 4 (the way through
  // (2,2) and the left column is 11).
  EXPECT_EQ(bound.teacher.route_length(), 9);
  EXPECT_EQ(bfs_moves_to_goal(maze, 0, 0), 9);
  const int expected[] = {kActionRight,   kActionRight,   kActionRight,
                          kActionRight,   kActionForward, kActionForward,
                          kActionForward, kActionForward, kActionLeft};
  for (size_t i = 0; i < sizeof(expected) / sizeof(expected[0]); ++i) {
    EXPECT_EQ(bound.teacher.action(maze.x(), maze.y()), expected[i]) << i;
    const StepResult result = maze.step(expected[i]);
    EXPECT_EQ(result.reward, i + 1 == 9 ? 1.0f : 0.0f) << i;
    EXPECT_EQ(result.terminal, i + 1 == 9) << i;
  }
  EXPECT_EQ(bound.teacher.action(3, 4), kTeacherAtGoal);
  EXPECT_EQ(bound.teacher.action(1, 3), kMazeTeacherNoRoute);  // a wall
  EXPECT_EQ(bound.teacher.action(-1, 0), kMazeTeacherNoRoute);
  EXPECT_EQ(bound.teacher.distance(1, 3), -1);
}

// Every free cell of many random mazes: the teacher's distance is the queue BFS's, and walking its
// actions reaches the goal in exactly that many moves without ever bumping into a wall.
TEST(MazeTeacher, RoutesAreShortestOnRandomMazesAgainstAQueueBfs) {
  std::mt19937 rng(7);
  int reachable = 0;
  int cut_off = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int32_t n = 2 + static_cast<int32_t>(rng() % 11);
    std::string layout(size_t(n) * n, '.');
    for (char& c : layout)
      c = rng() % 100 < 30 ? '#' : '.';
    const size_t start = rng() % layout.size();
    size_t goal = rng() % layout.size();
    if (goal == start) goal = (goal + 1) % layout.size();
    layout[start] = 'S';
    layout[goal] = 'G';
    Maze maze = make_maze(n, layout.c_str());
    BoundTeacher bound(maze);
    const int32_t reference = bfs_moves_to_goal(maze, maze.start_x(), maze.start_y());
    if (reference < 0) {
      ++cut_off;
      EXPECT_EQ(bound.status.code(), StatusCode::kFailedPrecondition) << layout;
      EXPECT_NE(std::string(bound.status.message()).find("cannot be reached"), std::string::npos);
      continue;
    }
    ++reachable;
    ASSERT_TRUE(bound.status.ok()) << bound.status.message();
    EXPECT_EQ(bound.teacher.route_length(), reference) << layout;
    for (int32_t x = 0; x < n; ++x) {
      for (int32_t y = 0; y < n; ++y) {
        if (maze.wall(x, y)) continue;
        const int32_t moves = bfs_moves_to_goal(maze, x, y);
        ASSERT_EQ(bound.teacher.distance(x, y), moves) << layout << " " << x << "," << y;
        if (moves <= 0) continue;
        ASSERT_TRUE(maze.place(x, y).ok());
        int32_t walked = 0;
        bool terminal = false;
        while (!terminal && walked <= moves) {
          const int action = bound.teacher.action(maze.x(), maze.y());
          ASSERT_GE(action, 0) << layout;
          const StepResult result = maze.step(action);
          ASSERT_GE(result.reward, 0.0f) << layout;
          terminal = result.terminal;
          ++walked;
        }
        EXPECT_TRUE(terminal);
        EXPECT_EQ(walked, moves) << layout << " from " << x << "," << y;
      }
    }
  }
  // Both kinds of maze were met (the seed is fixed; this guards the loop from testing nothing).
  EXPECT_GT(reachable, 40);
  EXPECT_GT(cut_off, 5);
}

TEST(MazeTeacher, FollowsTheSerpentineOfTheLargestMaze) {
  // 32x32: the rows y = 1, 3, ..., 29 are walls with one gap each, at x = 31 and x = 0 in turn,
  // so from (0,0) the only route runs the whole of each free row y = 0, 2, ..., 28 (15 rows of 31
  // moves), climbs 2 moves through each of the 15 gaps, and ends one move up from (31,30) at the
  // goal (31,31): 15 * 31 + 15 * 2 + 1 = 496 moves.
  const int32_t n = MazeConfig::kMaxSize;
  std::string layout;
  for (int32_t row = 0; row < n; ++row) {
    const int32_t y = n - 1 - row;
    std::string line(size_t(n), '.');
    if (y % 2 == 1 && y <= 29) {
      line.assign(size_t(n), '#');
      line[(y / 2) % 2 == 0 ? size_t(n - 1) : 0] = '.';
    }
    layout += line;
  }
  layout[size_t(n - 1) * n] = 'S';  // (0,0): the last text row's first character
  layout[size_t(n - 1)] = 'G';      // (31,31): the first text row's last character
  Maze maze = make_maze(n, layout.c_str());
  BoundTeacher bound(maze);
  ASSERT_TRUE(bound.status.ok()) << bound.status.message();
  EXPECT_EQ(bound.teacher.route_length(), 15 * 31 + 15 * 2 + 1);
  EXPECT_EQ(bfs_moves_to_goal(maze, 0, 0), 15 * 31 + 15 * 2 + 1);
}

TEST(MazeDemonstrations, RecordTheTeachersFramesAndActionsWithoutTheHeap) {
  Maze maze;
  BoundTeacher bound(maze);
  ASSERT_TRUE(bound.status.ok());
  EXPECT_EQ(maze_demonstration_pair_count(bound.teacher, 5), 45);
  EXPECT_EQ(maze_demonstration_pair_count(bound.teacher, 0), 0);
  std::vector<uint8_t> frames(size_t(45) * kFrameBytes, 7);
  std::vector<int32_t> actions(45, -9);
  int32_t count = -1;
  // Too small: nothing written, both numbers named.
  Status status = collect_maze_demonstrations(maze, bound.teacher, 5, frames.data(), actions.data(),
                                              44, &count);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::string(status.message()).find("need 45 pairs (5 episodes x 9 steps), capacity 44"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(count, 0);
  EXPECT_EQ(actions[0], -9);
  EXPECT_EQ(frames[0], 7);

  ASSERT_TRUE(maze.place(4, 2).ok());
  const uint64_t before = heap_guard::allocation_count();
  status = collect_maze_demonstrations(maze, bound.teacher, 5, frames.data(), actions.data(), 45,
                                       &count);
  EXPECT_EQ(heap_guard::allocation_count(), before);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(count, 45);
  EXPECT_EQ(maze.x(), 0);  // left at the start
  EXPECT_EQ(maze.y(), 0);
  // Each episode is the teacher's walk from the start, frames as the maze draws them.
  std::vector<uint8_t> expected(kFrameBytes);
  for (int episode = 0; episode < 5; ++episode) {
    maze.reset();
    for (int step = 0; step < 9; ++step) {
      const int i = episode * 9 + step;
      maze.observe(expected.data());
      EXPECT_EQ(std::memcmp(frames.data() + size_t(i) * kFrameBytes, expected.data(), kFrameBytes),
                0)
          << i;
      EXPECT_EQ(actions[i], bound.teacher.action(maze.x(), maze.y())) << i;
      maze.step(actions[i]);
    }
    EXPECT_TRUE(maze.at_goal());
  }
  // An unbound teacher is refused.
  MazeTeacher unbound;
  EXPECT_EQ(collect_maze_demonstrations(maze, unbound, 1, frames.data(), actions.data(), 45, &count)
                .code(),
            StatusCode::kFailedPrecondition);
}

TEST(MazeTeacher, RefusesAMazeWhoseGoalCannotBeReached) {
  // S at (0,1) is walled in by (1,1) and (0,0).
  Maze maze = make_maze(2, "S##G");
  BoundTeacher bound(maze);
  EXPECT_EQ(bound.status.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(std::string(bound.status.message())
                .find("the goal (1,0) cannot be reached from the start (0,1)"),
            std::string::npos)
      << bound.status.message();
  // Too small an arena names the block.
  Maze open;
  MazeTeacher teacher;
  uint8_t tiny[64];
  Arena arena(tiny, sizeof(tiny));
  const Status status = teacher.bind(open, arena);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::string(status.message()).find("maze_teacher.distance"), std::string::npos);
}

}  // namespace
}  // namespace rls
