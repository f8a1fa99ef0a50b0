#include "env/first_person_maze.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "env/builtin_maps.h"
#include "env/first_person_view.h"
#include "runtime/crc32.h"
#include "runtime/host/heap_guard.h"
#include "runtime/rng.h"
#include "tests/bind_matches_plan.h"
#include "tests/env/nav_test_maps.h"

namespace rls {
namespace {

using test_maps::parse_or_die;

NavMap builtin(const char* name) {
  return parse_or_die(find_builtin_map(name)->text);
}

// The header's numbering, written out: 1 + (x * height + y) * 4 + heading.
int32_t expected_id(const NavMap& map, int32_t x, int32_t y, int32_t heading) {
  return 1 + (x * map.height + y) * 4 + heading;
}

// A 3 x 3 map with no border (outside is wall):   y
//   "#G."                                          2
//   "..."                                          1
//   ">.#"                                          0
// start (0,0) facing east, goal (1,2), walls (0,2) and (2,0): 7 floor cells.
constexpr const char* kSmall = "#G.\n...\n>.#\n";

struct Expected {
  int action;
  float reward;
  bool terminal;
  int32_t x, y, heading;
};

TEST(FirstPersonMaze, StepsTurnMoveBumpAndReachTheGoal) {
  FirstPersonMaze maze;
  ASSERT_TRUE(FirstPersonMaze::create(parse_or_die(kSmall), &maze).ok());
  EXPECT_EQ(maze.action_count(), 3);
  EXPECT_EQ(maze.x(), 0);
  EXPECT_EQ(maze.y(), 0);
  EXPECT_EQ(maze.heading(), kHeadingEast);
  EXPECT_EQ(maze.state_id(), 2);  // 1 + (0 * 3 + 0) * 4 + 1
  // Worked by hand on the map above.
  const Expected walk[] = {
      {kTurnLeft, 0, false, 0, 0, kHeadingNorth},
      {kTurnRight, 0, false, 0, 0, kHeadingEast},
      {kTurnRight, 0, false, 0, 0, kHeadingSouth},
      {kMoveForward, -1, false, 0, 0, kHeadingSouth},
      {kTurnRight, 0, false, 0, 0, kHeadingWest},
      {kMoveForward, -1, false, 0, 0, kHeadingWest},
      {3, -1, false, 0, 0, kHeadingWest},
      {-1, -1, false, 0, 0, kHeadingWest},
      {1000, -1, false, 0, 0, kHeadingWest},
      {kTurnRight, 0, false, 0, 0, kHeadingNorth},
      {kMoveForward, 0, false, 0, 1, kHeadingNorth},
      {kMoveForward, -1, false, 0, 1, kHeadingNorth},
      {kTurnRight, 0, false, 0, 1, kHeadingEast},
      {kMoveForward, 0, false, 1, 1, kHeadingEast},
      {kTurnRight, 0, false, 1, 1, kHeadingSouth},
      {kMoveForward, 0, false, 1, 0, kHeadingSouth},
      {kTurnLeft, 0, false, 1, 0, kHeadingEast},
      {kMoveForward, -1, false, 1, 0, kHeadingEast},
      {kTurnLeft, 0, false, 1, 0, kHeadingNorth},
      {kMoveForward, 0, false, 1, 1, kHeadingNorth},
      {kMoveForward, 1, true, 1, 2, kHeadingNorth},
  };
  int i = 0;
  for (const Expected& e : walk) {
    const StepResult result = maze.step(e.action);
    SCOPED_TRACE(testing::Message() << "step " << i++ << " action " << e.action);
    EXPECT_EQ(result.reward, e.reward);
    EXPECT_EQ(result.terminal, e.terminal);
    EXPECT_EQ(maze.x(), e.x);
    EXPECT_EQ(maze.y(), e.y);
    EXPECT_EQ(maze.heading(), e.heading);
    EXPECT_EQ(maze.state_id(), expected_id(maze.map(), e.x, e.y, e.heading));
    EXPECT_EQ(maze.save_state(), maze.state_id());
  }
  EXPECT_TRUE(maze.at_goal());
  maze.reset();
  EXPECT_EQ(maze.state_id(), 2);
  // Four turns either way come back to the same heading.
  for (int action : {kTurnLeft, kTurnRight}) {
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(maze.step(action).reward, 0.0f);
    EXPECT_EQ(maze.heading(), kHeadingEast);
  }
}

TEST(FirstPersonMaze, RefusesMapsItCannotUseAndKeepsTheOldTask) {
  const NavMap good = parse_or_die(kSmall);
  FirstPersonMaze maze;
  ASSERT_TRUE(FirstPersonMaze::create(good, &maze).ok());
  ASSERT_EQ(maze.step(kTurnLeft).reward, 0.0f);
  std::vector<NavMap> bad(9, good);
  bad[0].start_x = 0, bad[0].start_y = 2;  // start on a wall
  bad[1].goal_x = 2, bad[1].goal_y = 0;    // goal on a wall
  bad[2].goal_x = 0, bad[2].goal_y = 0;    // goal on the start
  bad[3].start_heading = 4;
  bad[4].start_heading = -1;
  bad[5].width = 1;
  bad[6].width = 65;
  bad[7].height = 0;
  bad[8].start_x = 3;  // outside
  for (size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(FirstPersonMaze::create(bad[i], &maze).ok()) << i;
    EXPECT_EQ(maze.map().width, 3) << i;
    EXPECT_EQ(maze.heading(), kHeadingNorth) << i;  // not reset: the object was left alone
  }
  EXPECT_FALSE(FirstPersonMaze::create(good, nullptr).ok());
}

TEST(FirstPersonMaze, StatesRoundTripAndOnlyFloorStatesRestore) {
  Rng rng(8, 8);
  std::vector<NavMap> maps = {parse_or_die(kSmall), builtin("rooms3"), builtin("example")};
  for (int i = 0; i < 30; ++i)
    maps.push_back(test_maps::random_nav_map(rng, 2, 16, 35));
  for (const NavMap& map : maps) {
    FirstPersonMaze maze;
    FirstPersonMaze other;
    ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
    ASSERT_TRUE(FirstPersonMaze::create(map, &other).ok());
    std::vector<int32_t> floor_states;  // by cell index, then heading: increasing ids
    for (int32_t x = 0; x < map.width; ++x) {
      for (int32_t y = 0; y < map.height; ++y) {
        for (int32_t heading = 0; heading < 4; ++heading) {
          const int32_t id = expected_id(map, x, y, heading);
          if (test_maps::is_wall(map, x, y)) {
            EXPECT_FALSE(other.restore_state(id).ok()) << id;
            EXPECT_FALSE(maze.place(x, y, heading).ok());
            continue;
          }
          floor_states.push_back(id);
          ASSERT_TRUE(maze.place(x, y, heading).ok());
          EXPECT_EQ(maze.state_id(), id);
          ASSERT_TRUE(other.restore_state(maze.save_state()).ok());
          EXPECT_EQ(other.x(), x);
          EXPECT_EQ(other.y(), y);
          EXPECT_EQ(other.heading(), heading);
          EXPECT_EQ(other.state_id(), id);
        }
      }
    }
    std::sort(floor_states.begin(), floor_states.end());
    const int64_t last = int64_t{map.width} * map.height * 4;
    ASSERT_TRUE(other.restore_state(floor_states[0]).ok());
    for (int64_t bad : {int64_t{0}, int64_t{-1}, last + 1, last + 4, int64_t{INT64_MAX}}) {
      EXPECT_EQ(other.restore_state(bad).code(), StatusCode::kOutOfRange) << bad;
      EXPECT_EQ(other.state_id(), floor_states[0]);  // a refused restore leaves the state
    }
    EXPECT_EQ(maze.state_count(), 4 * map.free_cell_count());
    ASSERT_EQ(static_cast<size_t>(maze.state_count()), floor_states.size());
    for (int32_t i = 0; i < maze.state_count(); ++i)
      ASSERT_EQ(maze.state(i), floor_states[static_cast<size_t>(i)]) << i;
    EXPECT_EQ(maze.state(-1), 0);
    EXPECT_EQ(maze.state(maze.state_count()), 0);
  }
  FirstPersonMaze small;
  ASSERT_TRUE(FirstPersonMaze::create(parse_or_die(kSmall), &small).ok());
  EXPECT_EQ(small.state_count(), 28);  // 7 floor cells by hand
}

// A region of exactly `bytes` on a 64-byte boundary.
struct Region {
  explicit Region(size_t bytes) : storage(bytes + 64) {
    const uintptr_t base = reinterpret_cast<uintptr_t>(storage.data());
    arena = Arena(storage.data() + (64 - base % 64) % 64, bytes);
  }
  std::vector<uint8_t> storage;
  Arena arena;
};

TEST(FirstPersonMaze, TheViewCacheIsPlannedExactlyAndObservesTheRenderedViews) {
  Rng rng(31, 2);
  std::vector<NavMap> maps = {builtin("rooms3"), builtin("rooms5"), builtin("example")};
  for (int i = 0; i < 6; ++i)
    maps.push_back(test_maps::random_nav_map(rng, 2, 12, 30));
  std::vector<uint8_t> got(kFrameBytes);
  std::vector<uint8_t> want(kFrameBytes);
  for (const NavMap& map : maps) {
    Plan plan;
    FirstPersonMaze::plan_view_cache(map, plan);
    ASSERT_TRUE(plan.status().ok());
    ASSERT_EQ(plan.block_count(), 1);
    EXPECT_STREQ(plan.block(0).name, "first_person.views");
    EXPECT_EQ(plan.block(0).bytes, size_t(map.free_cell_count()) * 4 * kFrameBytes);
    {
      FirstPersonMaze probe;
      ASSERT_TRUE(FirstPersonMaze::create(map, &probe).ok());
      test_util::expect_bind_carves_plan(
          plan, [&](Arena& arena) { return probe.bind_view_cache(arena); });
    }
    FirstPersonMaze maze;
    ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
    Region region(plan.total_bytes());
    const Status status = maze.bind_view_cache(region.arena);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(region.arena.high_water(), plan.total_bytes());
    EXPECT_EQ(maze.bind_view_cache(region.arena).code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(FirstPersonMaze::create(map, &maze).code(), StatusCode::kFailedPrecondition);
    for (int32_t i = 0; i < maze.state_count(); ++i) {
      ASSERT_TRUE(maze.restore_state(maze.state(i)).ok());
      maze.observe(got.data());
      render_first_person_view(map, maze.x(), maze.y(), maze.heading(), want.data());
      ASSERT_EQ(got, want) << "state " << maze.state(i);
    }
  }
}

TEST(FirstPersonMaze, AFailedBindLeavesObserveRenderingAndNeitherAllocates) {
  const NavMap map = builtin("rooms3");
  FirstPersonMaze unbound;
  ASSERT_TRUE(FirstPersonMaze::create(map, &unbound).ok());
  Plan plan;
  FirstPersonMaze::plan_view_cache(map, plan);
  Region small(plan.total_bytes() - 64);
  EXPECT_EQ(unbound.bind_view_cache(small.arena).code(), StatusCode::kOutOfMemory);
  FirstPersonMaze bound;
  ASSERT_TRUE(FirstPersonMaze::create(map, &bound).ok());
  Region region(plan.total_bytes());
  ASSERT_TRUE(bound.bind_view_cache(region.arena).ok());
  std::vector<uint8_t> a(kFrameBytes);
  std::vector<uint8_t> b(kFrameBytes);
  std::vector<uint8_t> want(kFrameBytes);
  Rng rng(4, 4);
  int mismatches = 0;
  const uint64_t before = heap_guard::allocation_count();
  for (int step = 0; step < 2000; ++step) {
    const int action = static_cast<int>(rng.uniform_below(3));
    const StepResult r1 = unbound.step(action);
    const StepResult r2 = bound.step(action);
    if (r1.terminal) unbound.reset();
    if (r2.terminal) bound.reset();
    unbound.observe(a.data());
    bound.observe(b.data());
    render_first_person_view(map, bound.x(), bound.y(), bound.heading(), want.data());
    mismatches += (a != want || b != want || r1.reward != r2.reward) ? 1 : 0;
  }
  EXPECT_EQ(heap_guard::allocation_count(), before);
  EXPECT_EQ(mismatches, 0);
}

// The header of first_person_view.h: "with the tags every state of the built-in maps has a view
// of its own".
TEST(FirstPersonMaze, EveryStateOfTheBuiltinMapsHasAViewOfItsOwn) {
  size_t count = 0;
  const BuiltinMap* maps = builtin_maps(&count);
  std::vector<uint8_t> frame(kFrameBytes);
  for (size_t i = 0; i < count; ++i) {
    const NavMap map = parse_or_die(maps[i].text);
    std::set<std::string> views;
    int states = 0;
    for (int32_t x = 0; x < map.width; ++x) {
      for (int32_t y = 0; y < map.height; ++y) {
        if (test_maps::is_wall(map, x, y)) continue;
        for (int32_t heading = 0; heading < 4; ++heading) {
          render_first_person_view(map, x, y, heading, frame.data());
          views.emplace(frame.begin(), frame.end());
          ++states;
        }
      }
    }
    EXPECT_EQ(views.size(), static_cast<size_t>(states)) << maps[i].name;
  }
}

TEST(FirstPersonMaze, TheViewsOfRooms3HaveAGoldenChecksum) {
  // CRC32 of every view of the built-in map "rooms3", in state order (state(0), state(1), ...),
  // as observe() gives them. Recorded once on x86-64; the same constant is checked on every
  // architecture (the aarch64 build runs these tests under qemu), so a build whose raycaster
  // rounds differently fails here.
  constexpr uint32_t kGoldenRooms3 = 0x73a19904u;
  const NavMap map = builtin("rooms3");
  FirstPersonMaze maze;
  ASSERT_TRUE(FirstPersonMaze::create(map, &maze).ok());
  ASSERT_EQ(maze.state_count(), 4 * 17);  // 17 floor cells in rooms3, counted by hand
  Plan plan;
  FirstPersonMaze::plan_view_cache(map, plan);
  Region region(plan.total_bytes());
  FirstPersonMaze cached;
  ASSERT_TRUE(FirstPersonMaze::create(map, &cached).ok());
  ASSERT_TRUE(cached.bind_view_cache(region.arena).ok());
  std::vector<uint8_t> frame(kFrameBytes);
  uint32_t crc = 0;
  uint32_t cached_crc = 0;
  for (int32_t i = 0; i < maze.state_count(); ++i) {
    ASSERT_TRUE(maze.restore_state(maze.state(i)).ok());
    maze.observe(frame.data());
    crc = crc32(frame.data(), frame.size(), crc);
    ASSERT_TRUE(cached.restore_state(cached.state(i)).ok());
    cached.observe(frame.data());
    cached_crc = crc32(frame.data(), frame.size(), cached_crc);
  }
  EXPECT_EQ(crc, cached_crc);
  EXPECT_EQ(crc, kGoldenRooms3) << std::hex << "0x" << crc;
}

}  // namespace
}  // namespace rls
