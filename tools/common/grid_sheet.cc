#include "tools/common/grid_sheet.h"

#include <memory>

#include "env/digit_renderer.h"
#include "runtime/environment.h"
#include "tools/common/sheet_canvas.h"

namespace rls::tools {
namespace {

constexpr int kPitch = kFrameSide + kSheetSeparator;

// Top-left pixel of cell (x, y)'s image in a sheet `rows` cells high; rows are flipped so that y
// grows up the page.
void cell_origin(int32_t rows, int32_t x, int32_t y, int* left, int* top) {
  *left = kSheetSeparator + x * kPitch;
  *top = kSheetSeparator + (rows - 1 - y) * kPitch;
}

// Paints the separator ring around a cell, so the marker never covers the observation itself.
void frame_cell(SheetCanvas& canvas, int32_t rows, int32_t x, int32_t y, Rgb colour) {
  int left, top;
  cell_origin(rows, x, y, &left, &top);
  canvas.ring(left, top, kFrameSide, kFrameSide, kSheetSeparator, colour);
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
  SheetCanvas canvas(s, s, rgb);
  canvas.fill(0, 0, s, s, kSheetBackground);
  uint8_t frame[kFrameBytes];
  for (int32_t x = 0; x < n; ++x) {
    for (int32_t y = 0; y < n; ++y) {
      render_cell_number(static_cast<uint32_t>(grid.cell_number(x, y)), frame);
      int left, top;
      cell_origin(n, x, y, &left, &top);
      canvas.grey(left, top, frame);
    }
  }
  const GridConfig& config = grid.config();
  frame_cell(canvas, n, config.start_x, config.start_y, kSheetStart);
  frame_cell(canvas, n, config.goal_x, config.goal_y, kSheetGoal);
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
  SheetCanvas canvas(*width, *height, rgb);
  canvas.fill(0, 0, *width, *height, kSheetBackground);
  // A copy to walk: observe() draws where the maze stands.
  auto walker = std::make_unique<Maze>(maze);
  uint8_t frame[kFrameBytes];
  for (int32_t x = 0; x < maze.width(); ++x) {
    for (int32_t y = 0; y < maze.height(); ++y) {
      int left, top;
      cell_origin(maze.height(), x, y, &left, &top);
      if (maze.blocked(x, y)) {
        canvas.fill(left, top, kFrameSide, kFrameSide, kSheetWall);
        continue;
      }
      RLS_RETURN_IF_ERROR(walker->place(x, y));
      walker->observe(frame);
      canvas.grey(left, top, frame);
    }
  }
  frame_cell(canvas, maze.height(), maze.start_x(), maze.start_y(), kSheetStart);
  frame_cell(canvas, maze.height(), maze.goal_x(), maze.goal_y(), kSheetGoal);
  return Status::Ok();
}

}  // namespace rls::tools
