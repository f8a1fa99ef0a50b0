// Test helpers shared by the navigation tests (nav_map, first-person view, maze and teacher):
// random NavMaps built field by field (not parsed, so that maps whose goal cannot be reached can
// be made too), a cell-wall lookup written from the header's documented layout, and a plain
// breadth-first search over floor cells with a std::deque, the references the library's own
// searches are held against.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <deque>
#include <vector>

#include "env/nav_map.h"
#include "runtime/rng.h"

namespace rls::test_maps {

// Parses map text that must be valid (a test failure otherwise).
inline NavMap parse_or_die(const char* text) {
  NavMap map;
  const Status status = parse_nav_map(text, std::strlen(text), &map, nullptr);
  EXPECT_TRUE(status.ok()) << status.message();
  return map;
}

// Wall lookup from the documented layout (cell index x * height + y, outside is wall), not
// through NavMap::blocked.
inline bool is_wall(const NavMap& map, int32_t x, int32_t y) {
  if (x < 0 || y < 0 || x >= map.width || y >= map.height) return true;
  return map.walls[x * map.height + y] != 0;
}

// A width x height map, sides uniform in [min_side, max_side], each cell a wall with probability
// wall_percent / 100; start and goal are distinct floor cells at random, the heading random.
// Whether the goal can be reached is left to chance.
inline NavMap random_nav_map(Rng& rng, int32_t min_side, int32_t max_side, uint32_t wall_percent) {
  NavMap map;
  const auto span = static_cast<uint32_t>(max_side - min_side + 1);
  map.width = min_side + static_cast<int32_t>(rng.uniform_below(span));
  map.height = min_side + static_cast<int32_t>(rng.uniform_below(span));
  for (int32_t i = 0; i < map.width * map.height; ++i)
    map.walls[i] = rng.uniform_below(100) < wall_percent ? 1 : 0;
  const auto cells = static_cast<uint32_t>(map.width * map.height);
  const auto start = static_cast<int32_t>(rng.uniform_below(cells));
  auto goal = static_cast<int32_t>(rng.uniform_below(cells - 1));
  if (goal >= start) ++goal;  // distinct from the start
  map.start_x = start / map.height;
  map.start_y = start % map.height;
  map.goal_x = goal / map.height;
  map.goal_y = goal % map.height;
  map.walls[start] = 0;
  map.walls[goal] = 0;
  map.start_heading = static_cast<int32_t>(rng.uniform_below(4));
  return map;
}

// Moves between 4-connected floor cells from (from_x, from_y) to every cell, by [x][y]; -1 where
// no path exists.
inline std::vector<std::vector<int32_t>> cell_distances(const NavMap& map, int32_t from_x,
                                                        int32_t from_y) {
  std::vector<std::vector<int32_t>> distance(map.width, std::vector<int32_t>(map.height, -1));
  std::deque<std::pair<int32_t, int32_t>> queue;
  distance[from_x][from_y] = 0;
  queue.emplace_back(from_x, from_y);
  const int32_t offsets[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    for (const auto& offset : offsets) {
      const int32_t nx = x + offset[0];
      const int32_t ny = y + offset[1];
      if (is_wall(map, nx, ny) || distance[nx][ny] >= 0) continue;
      distance[nx][ny] = distance[x][y] + 1;
      queue.emplace_back(nx, ny);
    }
  }
  return distance;
}

// The fewest moves from the map's start to its goal, -1 when unreachable.
inline int32_t reference_floor_distance(const NavMap& map) {
  return cell_distances(map, map.start_x, map.start_y)[map.goal_x][map.goal_y];
}

}  // namespace rls::test_maps
