#include "env/first_person_teacher.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "env/builtin_maps.h"
#include "env/first_person_maze.h"
#include "env/first_person_view.h"
#include "env/teacher_policy.h"
#include "runtime/host/heap_guard.h"
#include "runtime/rng.h"
#include "tests/bind_matches_plan.h"
#include "tests/env/nav_test_maps.h"

namespace rls {
namespace {

using test_maps::parse_or_die;

// ---- The reference: (x, y, heading) states, the task's rules written out, a queue BFS. ----

struct State {
  int32_t x, y, h;
};

// Turning left is heading - 1, right heading + 1 (mod 4); forward moves one cell along the
// heading (north y + 1, east x + 1, south y - 1, west x - 1) unless that cell is a wall or off
// the map, where the agent stays.
State transition(const NavMap& map, State s, int action) {
  static const int32_t kStep[4][2] = {{0, 1}, {1, 0}, {0, -1}, {-1, 0}};
  if (action == 0) return {s.x, s.y, (s.h + 3) % 4};
  if (action == 1) return {s.x, s.y, (s.h + 1) % 4};
  const State next{s.x + kStep[s.h][0], s.y + kStep[s.h][1], s.h};
  return test_maps::is_wall(map, next.x, next.y) ? s : next;
}

// Actions to the goal from every state, by [(x * height + y) * 4 + h]; -1 where none.
struct ReferenceTable {
  const NavMap* map;
  std::vector<int32_t> distance;
  int32_t at(State s) const { return distance[size_t((s.x * map->height + s.y) * 4 + s.h)]; }
};

ReferenceTable reference_search(const NavMap& map) {
  const int32_t states = map.width * map.height * 4;
  auto index = [&](State s) { return (s.x * map.height + s.y) * 4 + s.h; };
  // Predecessors: u -> transition(u, a) for every floor state u outside the goal (the episode
  // ends on entering the goal, so nothing leaves it).
  std::vector<std::vector<int32_t>> predecessors(static_cast<size_t>(states));
  std::vector<State> state_of(static_cast<size_t>(states));
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      for (int32_t h = 0; h < 4; ++h) {
        const State u{x, y, h};
        state_of[size_t(index(u))] = u;
        if (test_maps::is_wall(map, x, y) || (x == map.goal_x && y == map.goal_y)) continue;
        for (int a = 0; a < 3; ++a)
          predecessors[size_t(index(transition(map, u, a)))].push_back(index(u));
      }
    }
  }
  ReferenceTable table{&map, std::vector<int32_t>(static_cast<size_t>(states), -1)};
  std::deque<int32_t> queue;
  for (int32_t h = 0; h < 4; ++h) {
    const int32_t goal = index({map.goal_x, map.goal_y, h});
    table.distance[size_t(goal)] = 0;
    queue.push_back(goal);
  }
  while (!queue.empty()) {
    const int32_t v = queue.front();
    queue.pop_front();
    for (const int32_t u : predecessors[size_t(v)]) {
      if (table.distance[size_t(u)] >= 0) continue;
      table.distance[size_t(u)] = table.distance[size_t(v)] + 1;
      queue.push_back(u);
    }
  }
  return table;
}

// A teacher bound in a region of exactly its planned size.
struct BoundTeacher {
  explicit BoundTeacher(const FirstPersonMaze& maze) {
    FirstPersonTeacher::plan(maze.map(), plan);
    region.resize(plan.total_bytes() + 64);
    const uintptr_t base = reinterpret_cast<uintptr_t>(region.data());
    arena = Arena(region.data() + (64 - base % 64) % 64, plan.total_bytes());
    status = teacher.bind(maze, arena);
  }
  Plan plan;
  std::vector<uint8_t> region;
  Arena arena;
  FirstPersonTeacher teacher;
  Status status;
};

// Everything the teacher says on `map` against the reference. Returns how many states had
// turning left and right both optimal while forward was not (the tie the order settles).
int check_teacher(const NavMap& map, const FirstPersonTeacher& teacher, const ReferenceTable& ref,
                  FirstPersonMaze& maze) {
  int left_right_ties = 0;
  const int kOrder[3] = {kMoveForward, kTurnLeft, kTurnRight};
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      for (int32_t h = 0; h < 4; ++h) {
        const State s{x, y, h};
        const int32_t d = ref.at(s);
        SCOPED_TRACE(testing::Message() << "state " << x << "," << y << " heading " << h);
        EXPECT_EQ(teacher.distance(x, y, h), d);
        const int action = teacher.action(x, y, h);
        const int32_t id = 1 + (x * map.height + y) * 4 + h;
        EXPECT_EQ(teacher.action_at(id), action);
        if (d < 0) {
          EXPECT_EQ(action, kFirstPersonTeacherNoRoute);
          continue;
        }
        if (d == 0) {
          EXPECT_EQ(action, kTeacherAtGoal);
          continue;
        }
        int expected = -9;
        bool optimal[3] = {};
        for (int a : kOrder) {
          optimal[a] = ref.at(transition(map, s, a)) == d - 1;
          if (optimal[a] && expected < 0) expected = a;
        }
        EXPECT_EQ(action, expected);
        left_right_ties += !optimal[kMoveForward] && optimal[kTurnLeft] && optimal[kTurnRight];
        // And in the environment itself the action brings the agent one action closer.
        EXPECT_TRUE(maze.place(x, y, h).ok());
        const StepResult result = maze.step(action);
        EXPECT_EQ(ref.at({maze.x(), maze.y(), maze.heading()}), d - 1);
        EXPECT_EQ(result.terminal, d == 1);
        EXPECT_EQ(result.reward, d == 1 ? 1.0f : 0.0f);
      }
    }
  }
  EXPECT_EQ(teacher.distance(-1, 0, 0), -1);
  EXPECT_EQ(teacher.distance(map.width, 0, 0), -1);
  EXPECT_EQ(teacher.distance(0, map.height, 0), -1);
  EXPECT_EQ(teacher.distance(map.start_x, map.start_y, 4), -1);
  EXPECT_EQ(teacher.action_at(0), kFirstPersonTeacherNoRoute);
  EXPECT_EQ(teacher.action_at(int64_t{map.width} * map.height * 4 + 1), kFirstPersonTeacherNoRoute);
  return left_right_ties;
}

// Records `episodes` and replays them in a fresh maze: every action the teacher's, every frame
// the view rendered in that state, the last step of each episode the goal.
void check_recording(const NavMap& map, const FirstPersonTeacher& teacher, int32_t episodes) {
  FirstPersonMaze maze;
  ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
  const int32_t route = teacher.route_length();
  const size_t pairs = size_t(episodes) * route;
  std::vector<uint8_t> frames(pairs * kFrameBytes + 1, 0xEE);
  std::vector<int32_t> actions(pairs + 1, -7);
  int32_t count = -1;
  ASSERT_TRUE(maze.place(map.start_x, map.start_y, (map.start_heading + 2) % 4).ok());
  const uint64_t before = heap_guard::allocation_count();
  const Status status = record_teacher_episodes(
      maze, teacher, episodes, frames.data(), actions.data(), static_cast<int32_t>(pairs), &count);
  EXPECT_EQ(heap_guard::allocation_count(), before);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(count, static_cast<int32_t>(pairs));
  EXPECT_EQ(frames[pairs * kFrameBytes], 0xEE);  // nothing past the pairs
  EXPECT_EQ(actions[pairs], -7);
  EXPECT_EQ(maze.state_id(), 1 + (map.start_x * map.height + map.start_y) * 4 + map.start_heading);
  FirstPersonMaze replay;
  ASSERT_TRUE(FirstPersonMaze::create(map, &replay).ok());
  std::vector<uint8_t> view(kFrameBytes);
  for (int32_t episode = 0; episode < episodes; ++episode) {
    replay.reset();
    for (int32_t step = 0; step < route; ++step) {
      const size_t i = size_t(episode) * route + step;
      render_first_person_view(map, replay.x(), replay.y(), replay.heading(), view.data());
      ASSERT_EQ(std::memcmp(frames.data() + i * kFrameBytes, view.data(), kFrameBytes), 0) << i;
      const StepResult result = replay.step(actions[i]);
      ASSERT_EQ(result.terminal, step == route - 1) << i;
      ASSERT_EQ(result.reward, step == route - 1 ? 1.0f : 0.0f) << i;
    }
    EXPECT_TRUE(replay.at_goal());
  }
}

TEST(FirstPersonTeacher, MatchesAQueueBfsOnRandomMaps) {
  Rng rng(1234, 5);
  int checked = 0;
  int refused = 0;
  int ties = 0;
  for (int trial = 0; checked < 120 && trial < 2000; ++trial) {
    const NavMap map =
        test_maps::random_nav_map(rng, 2, 12, static_cast<uint32_t>(rng.uniform_below(46)));
    FirstPersonMaze maze;
    ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
    const ReferenceTable ref = reference_search(map);
    const int32_t from_start = ref.at({map.start_x, map.start_y, map.start_heading});
    BoundTeacher bound(maze);
    SCOPED_TRACE(testing::Message() << "trial " << trial << " " << map.width << "x" << map.height);
    if (from_start < 0) {
      // A map the parser would refuse: the teacher refuses it too.
      EXPECT_EQ(bound.status.code(), StatusCode::kFailedPrecondition);
      ++refused;
      continue;
    }
    ASSERT_TRUE(bound.status.ok()) << bound.status.message();
    EXPECT_EQ(bound.arena.high_water(), bound.plan.total_bytes());
    EXPECT_EQ(bound.teacher.route_length(), from_start);
    ties += check_teacher(map, bound.teacher, ref, maze);
    check_recording(map, bound.teacher, 1 + trial % 3);
    ++checked;
  }
  EXPECT_EQ(checked, 120);
  EXPECT_GT(refused, 0);
  EXPECT_GT(ties, 0);  // the LEFT-before-RIGHT order was exercised
}

TEST(FirstPersonTeacher, CarvesItsPlanAndRefusesASecondBind) {
  const NavMap map = parse_or_die(find_builtin_map("rooms5")->text);
  FirstPersonMaze maze;
  ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
  Plan plan;
  FirstPersonTeacher::plan(map, plan);
  ASSERT_EQ(plan.block_count(), 1);
  EXPECT_STREQ(plan.block(0).name, "first_person_teacher.distance");
  EXPECT_EQ(plan.block(0).bytes, size_t(map.cell_count()) * 4 * sizeof(int32_t));
  FirstPersonTeacher probe;
  test_util::expect_bind_carves_plan(plan, [&](Arena& arena) { return probe.bind(maze, arena); });
  BoundTeacher bound(maze);
  ASSERT_TRUE(bound.status.ok());
  EXPECT_EQ(bound.teacher.bind(maze, bound.arena).code(), StatusCode::kFailedPrecondition);
  // Too small an arena names the block.
  FirstPersonTeacher teacher;
  uint8_t tiny[64];
  Arena arena(tiny, sizeof tiny);
  const Status status = teacher.bind(maze, arena);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "first_person_teacher.distance"), nullptr);
  // Unbound, it has no route and no actions.
  EXPECT_EQ(teacher.route_length(), -1);
  EXPECT_EQ(teacher.action_at(1 + (1 * map.height + 1) * 4), kFirstPersonTeacherNoRoute);
  int32_t count = -1;
  uint8_t frame[kFrameBytes];
  int32_t action = 0;
  EXPECT_EQ(record_teacher_episodes(maze, teacher, 1, frame, &action, 1, &count).code(),
            StatusCode::kFailedPrecondition);
}

TEST(FirstPersonTeacher, RoutesOfTheBuiltinMapsAreTheDescribedLengths) {
  // rooms3 by hand from (1,1) facing north: forward 2, right, forward 2, right, forward 2, left,
  // forward 2, left, forward 4: 16 actions.
  size_t count = 0;
  const BuiltinMap* maps = builtin_maps(&count);
  for (size_t i = 0; i < count; ++i) {
    const NavMap map = parse_or_die(maps[i].text);
    FirstPersonMaze maze;
    ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
    BoundTeacher bound(maze);
    ASSERT_TRUE(bound.status.ok()) << maps[i].name;
    const ReferenceTable ref = reference_search(map);
    EXPECT_EQ(bound.teacher.route_length(), ref.at({map.start_x, map.start_y, map.start_heading}))
        << maps[i].name;
    const char* actions = std::strstr(maps[i].description, " actions first-person");
    if (actions != nullptr) {
      const char* p = actions;
      while (p > maps[i].description && p[-1] >= '0' && p[-1] <= '9')
        --p;
      EXPECT_EQ(bound.teacher.route_length(), std::atoi(p)) << maps[i].name;
    }
    if (std::strcmp(maps[i].name, "rooms3") == 0) {
      EXPECT_EQ(bound.teacher.route_length(), 16);
      const int hand[] = {2, 2, 1, 2, 2, 1, 2, 2, 0, 2, 2, 0, 2, 2, 2, 2};
      for (int k = 0; k < 16; ++k) {
        EXPECT_EQ(bound.teacher.action_at(maze.save_state()), hand[k]) << k;
        maze.step(hand[k]);
      }
      EXPECT_TRUE(maze.at_goal());
    }
  }
}

TEST(FirstPersonTeacher, RecordingRefusesTooSmallACapacityAndWritesNothing) {
  const NavMap map = parse_or_die(find_builtin_map("rooms3")->text);
  FirstPersonMaze maze;
  ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
  BoundTeacher bound(maze);
  ASSERT_TRUE(bound.status.ok());
  const int32_t route = bound.teacher.route_length();  // 16, see above
  std::vector<uint8_t> frames(size_t(3) * route * kFrameBytes, 0x5A);
  std::vector<int32_t> actions(size_t(3) * route, -3);
  int32_t count = -1;
  const Status status = record_teacher_episodes(maze, bound.teacher, 3, frames.data(),
                                                actions.data(), 3 * route - 1, &count);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "need 48 pairs (3 episodes x 16 steps), capacity 47"),
            nullptr)
      << status.message();
  EXPECT_EQ(count, 0);
  for (const uint8_t byte : frames)
    ASSERT_EQ(byte, 0x5A);
  for (const int32_t a : actions)
    ASSERT_EQ(a, -3);
  // No episodes is no pairs; negative episodes and a null count are refused.
  EXPECT_TRUE(record_teacher_episodes(maze, bound.teacher, 0, nullptr, nullptr, 0, &count).ok());
  EXPECT_EQ(count, 0);
  EXPECT_FALSE(record_teacher_episodes(maze, bound.teacher, -1, frames.data(), actions.data(),
                                       3 * route, &count)
                   .ok());
  EXPECT_FALSE(
      record_teacher_episodes(maze, bound.teacher, 1, frames.data(), actions.data(), route, nullptr)
          .ok());
}

}  // namespace
}  // namespace rls
