// Generated perfect mazes: a random spanning tree of a W x H lattice of cells (every cell reachable
// from every other by exactly one path), carved by a depth-first search with backtracking, the
// generator behind MiniWorld's Maze tasks. Cells sit at the odd coordinates of a
// (2W + 1) x (2H + 1) map, walls between and around them; the start is the bottom-left cell,
// facing up the page, the goal the top-right cell. The same seed gives the same maze on every
// machine (PCG32, integers only).
#pragma once

#include <cstdint>

#include "env/nav_map.h"
#include "runtime/status.h"

namespace rls {

struct MazeGeneratorConfig {
  static constexpr int32_t kMinCells = 1;
  static constexpr int32_t kMaxCells = (NavMap::kMaxSide - 1) / 2;  // 31: a 63 x 63 map

  int32_t cells_x = 3;
  int32_t cells_y = 3;
  uint64_t seed = 1;
};

// kOutOfRange outside kMinCells..kMaxCells, or for a 1 x 1 lattice (start and goal would be one
// cell); *out is replaced only on success.
Status generate_perfect_maze(const MazeGeneratorConfig& config, NavMap* out);

}  // namespace rls
