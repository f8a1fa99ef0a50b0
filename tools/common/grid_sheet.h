// The whole grid in one RGB picture, laid out like the paper's Fig. 2: row y = N-1 at the top,
// x from left to right, every cell's 84x84 observation separated by thin grey lines, the start
// framed in green and the goal in red. For people; the agent never sees it.
#pragma once

#include <cstdint>
#include <vector>

#include "env/grid_nav.h"
#include "env/maze.h"
#include "runtime/status.h"

namespace rls::tools {

constexpr int kSheetSeparator = 3;
// 50 megapixels (150 MB of RGB) keeps a sheet viewable and its PNG far from the 2 GB chunk limit;
// it allows grids up to 81 x 81.
constexpr uint64_t kMaxSheetPixels = 50000000;

// Side of the square sheet in pixels for an N x N grid.
uint64_t sheet_side(int32_t grid_size);
// The largest grid whose sheet stays within kMaxSheetPixels.
int32_t max_sheet_grid_size();

// kOutOfRange above kMaxSheetPixels; otherwise *rgb holds side * side * 3 bytes.
Status render_grid_sheet(const GridNav& grid, std::vector<uint8_t>* rgb, int* side);

// The maze the same way (W x H cells, walls dark grey): *rgb holds width * height * 3 bytes.
Status render_maze_sheet(const Maze& maze, std::vector<uint8_t>* rgb, int* width, int* height);

}  // namespace rls::tools
