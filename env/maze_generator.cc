#include "env/maze_generator.h"

#include "runtime/rng.h"

namespace rls {
namespace {

// The generator's own PCG32 stream, apart from every stream the agent uses.
constexpr uint64_t kGeneratorStream = 0x6d617a65;  // "maze"

}  // namespace

Status generate_perfect_maze(const MazeGeneratorConfig& config, NavMap* out) {
  using C = MazeGeneratorConfig;
  if (out == nullptr) return Status::Error(StatusCode::kInvalidArgument, "maze generator: null");
  if (config.cells_x < C::kMinCells || config.cells_x > C::kMaxCells ||
      config.cells_y < C::kMinCells || config.cells_y > C::kMaxCells) {
    return Status::Error(StatusCode::kOutOfRange,
                         "maze generator: %dx%d cells; each side must be %d..%d (a map of at most "
                         "%dx%d)",
                         config.cells_x, config.cells_y, C::kMinCells, C::kMaxCells,
                         NavMap::kMaxSide - 1, NavMap::kMaxSide - 1);
  }
  if (config.cells_x * config.cells_y < 2) {
    return Status::Error(StatusCode::kOutOfRange,
                         "maze generator: a 1x1 maze has no room for a start and a goal");
  }
  NavMap map;
  map.width = 2 * config.cells_x + 1;
  map.height = 2 * config.cells_y + 1;
  for (int32_t i = 0; i < map.cell_count(); ++i)
    map.walls[i] = 1;
  // Cell (i, j) by i * cells_y + j; the stack holds the path of the search.
  uint8_t visited[C::kMaxCells * C::kMaxCells] = {};
  int16_t stack[C::kMaxCells * C::kMaxCells];
  int32_t depth = 0;
  Rng rng(config.seed, kGeneratorStream);
  stack[depth++] = 0;
  visited[0] = 1;
  map.walls[map.cell_index(1, 1)] = 0;
  while (depth > 0) {
    const int32_t cell = stack[depth - 1];
    const int32_t i = cell / config.cells_y;
    const int32_t j = cell % config.cells_y;
    int32_t choices[kHeadingCount];
    int32_t count = 0;
    for (int32_t heading = 0; heading < kHeadingCount; ++heading) {
      int32_t ni = 0, nj = 0;
      step_along(heading, i, j, &ni, &nj);
      if (ni < 0 || nj < 0 || ni >= config.cells_x || nj >= config.cells_y) continue;
      if (visited[ni * config.cells_y + nj] == 0) choices[count++] = heading;
    }
    if (count == 0) {
      --depth;
      continue;
    }
    const int32_t heading = choices[rng.uniform_below(static_cast<uint32_t>(count))];
    int32_t ni = 0, nj = 0;
    step_along(heading, i, j, &ni, &nj);
    // Open the wall between the two cells and the new cell itself.
    map.walls[map.cell_index(i + ni + 1, j + nj + 1)] = 0;
    map.walls[map.cell_index(2 * ni + 1, 2 * nj + 1)] = 0;
    visited[ni * config.cells_y + nj] = 1;
    stack[depth++] = static_cast<int16_t>(ni * config.cells_y + nj);
  }
  map.start_x = 1;
  map.start_y = 1;
  map.start_heading = kHeadingNorth;
  map.goal_x = 2 * config.cells_x - 1;
  map.goal_y = 2 * config.cells_y - 1;
  *out = map;
  return Status::Ok();
}

}  // namespace rls
