#include "tools/sim/grid_sheet.h"

#include <memory>

#include "env/digit_renderer.h"
#include "runtime/environment.h"

namespace rls::sim {
namespace {

struct Rgb {
  uint8_t r, g, b;
};
constexpr Rgb kSeparatorColour = {160, 160, 160};
constexpr Rgb kStartColour = {0, 170, 0};
constexpr Rgb kGoalColour = {220, 0, 0};
constexpr Rgb kWallColour = {60, 60, 60};

constexpr int kPitch = kFrameSide + kSheetSeparator;

// Top-left pixel of cell (x, y)'s image in a sheet `rows` cells high; rows are flipped so that y
// grows up the page.
void cell_origin(int32_t rows, int32_t x, int32_t y, int* left, int* top) {
  *left = kSheetSeparator + x * kPitch;
  *top = kSheetSeparator + (rows - 1 - y) * kPitch;
}

void fill(std::vector<uint8_t>* rgb, int side, int left, int top, int width, int height,
          Rgb colour) {
  for (int y = top; y < top + height; ++y) {
    uint8_t* row = rgb->data() + (size_t(y) * side + left) * 3;
    for (int x = 0; x < width; ++x) {
      row[3 * x] = colour.r;
      row[3 * x + 1] = colour.g;
      row[3 * x + 2] = colour.b;
    }
  }
}

// Paints the separator ring around a cell, so the marker never covers the observation itself.
void frame_cell(std::vector<uint8_t>* rgb, int side, int32_t rows, int32_t x, int32_t y,
                Rgb colour) {
  int left, top;
  cell_origin(rows, x, y, &left, &top);
  const int outer = kFrameSide + 2 * kSheetSeparator;
  left -= kSheetSeparator;
  top -= kSheetSeparator;
  fill(rgb, side, left, top, outer, kSheetSeparator, colour);
  fill(rgb, side, left, top + outer - kSheetSeparator, outer, kSheetSeparator, colour);
  fill(rgb, side, left, top, kSheetSeparator, outer, colour);
  fill(rgb, side, left + outer - kSheetSeparator, top, kSheetSeparator, outer, colour);
}

void grey_frame(std::vector<uint8_t>* rgb, int side, int left, int top, const uint8_t* frame) {
  for (int row = 0; row < kFrameSide; ++row) {
    uint8_t* out = rgb->data() + (size_t(top + row) * side + left) * 3;
    for (int col = 0; col < kFrameSide; ++col) {
      const uint8_t value = frame[row * kFrameSide + col];
      out[3 * col] = out[3 * col + 1] = out[3 * col + 2] = value;
    }
  }
}

}  // namespace

uint64_t sheet_side(int32_t grid_size) {
  return uint64_t(grid_size) * kPitch + kSheetSeparator;
}

int32_t max_sheet_grid_size() {
  int32_t size = 1;
  while (sheet_side(size + 1) * sheet_side(size + 1) <= kMaxSheetPixels)
    ++size;
  return size;
}

Status render_grid_sheet(const GridNav& grid, std::vector<uint8_t>* rgb, int* side_out) {
  const int32_t n = grid.size();
  const uint64_t side = sheet_side(n);
  if (side * side > kMaxSheetPixels) {
    return Status::Error(
        StatusCode::kOutOfRange, "a %dx%d sheet is %s pixels, over the %s limit (grids up to %d)",
        n, n, grouped(side * side).text, grouped(kMaxSheetPixels).text, max_sheet_grid_size());
  }
  const int s = static_cast<int>(side);
  rgb->assign(size_t(s) * s * 3, 0);
  fill(rgb, s, 0, 0, s, s, kSeparatorColour);
  uint8_t frame[kFrameBytes];
  for (int32_t x = 0; x < n; ++x) {
    for (int32_t y = 0; y < n; ++y) {
      render_cell_number(static_cast<uint32_t>(grid.cell_number(x, y)), frame);
      int left, top;
      cell_origin(n, x, y, &left, &top);
      grey_frame(rgb, s, left, top, frame);
    }
  }
  const GridConfig& config = grid.config();
  frame_cell(rgb, s, n, config.start_x, config.start_y, kStartColour);
  frame_cell(rgb, s, n, config.goal_x, config.goal_y, kGoalColour);
  *side_out = s;
  return Status::Ok();
}

Status render_maze_sheet(const Maze& maze, std::vector<uint8_t>* rgb, int* width, int* height) {
  const uint64_t w = uint64_t(maze.width()) * kPitch + kSheetSeparator;
  const uint64_t h = uint64_t(maze.height()) * kPitch + kSheetSeparator;
  if (w * h > kMaxSheetPixels) {
    return Status::Error(StatusCode::kOutOfRange,
                         "a %dx%d maze's sheet is %s pixels, over the %s limit", maze.width(),
                         maze.height(), grouped(w * h).text, grouped(kMaxSheetPixels).text);
  }
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  rgb->assign(size_t(w) * size_t(h) * 3, 0);
  fill(rgb, *width, 0, 0, *width, *height, kSeparatorColour);
  // A copy to walk: observe() draws where the maze stands.
  auto walker = std::make_unique<Maze>(maze);
  uint8_t frame[kFrameBytes];
  for (int32_t x = 0; x < maze.width(); ++x) {
    for (int32_t y = 0; y < maze.height(); ++y) {
      int left, top;
      cell_origin(maze.height(), x, y, &left, &top);
      if (maze.blocked(x, y)) {
        fill(rgb, *width, left, top, kFrameSide, kFrameSide, kWallColour);
        continue;
      }
      RLS_RETURN_IF_ERROR(walker->place(x, y));
      walker->observe(frame);
      grey_frame(rgb, *width, left, top, frame);
    }
  }
  frame_cell(rgb, *width, maze.height(), maze.start_x(), maze.start_y(), kStartColour);
  frame_cell(rgb, *width, maze.height(), maze.goal_x(), maze.goal_y(), kGoalColour);
  return Status::Ok();
}

}  // namespace rls::sim
