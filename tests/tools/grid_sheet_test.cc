#include "tools/common/grid_sheet.h"

#include <gtest/gtest.h>

#include <vector>

#include "env/digit_renderer.h"
#include "runtime/environment.h"

namespace rls::tools {
namespace {

GridNav paper_grid(int32_t n) {
  GridNav grid;
  EXPECT_TRUE(GridNav::create(GridConfig::paper(n), &grid).ok());
  return grid;
}

struct Pixel {
  uint8_t r, g, b;
  bool operator==(const Pixel& o) const { return r == o.r && g == o.g && b == o.b; }
};

Pixel at(const std::vector<uint8_t>& rgb, int side, int x, int y) {
  const uint8_t* p = &rgb[(size_t(y) * side + x) * 3];
  return {p[0], p[1], p[2]};
}

TEST(GridSheet, LaysCellsOutLikeThePapersFigureTwo) {
  const GridNav grid = paper_grid(5);
  std::vector<uint8_t> rgb;
  int side = 0;
  ASSERT_TRUE(render_grid_sheet(grid, &rgb, &side).ok());
  const int pitch = kFrameSide + kSheetSeparator;
  ASSERT_EQ(side, 5 * pitch + kSheetSeparator);
  ASSERT_EQ(rgb.size(), size_t(side) * side * 3);
  std::vector<uint8_t> frame(kFrameBytes);
  for (int32_t x = 0; x < 5; ++x) {
    for (int32_t y = 0; y < 5; ++y) {
      render_cell_number(static_cast<uint32_t>(grid.cell_number(x, y)), frame.data());
      const int left = kSheetSeparator + x * pitch;
      const int top = kSheetSeparator + (4 - y) * pitch;  // row y = N-1 at the top
      for (int row = 0; row < kFrameSide; ++row) {
        for (int col = 0; col < kFrameSide; ++col) {
          const uint8_t v = frame[row * kFrameSide + col];
          ASSERT_EQ(at(rgb, side, left + col, top + row), (Pixel{v, v, v}))
              << "cell (" << x << "," << y << ")";
        }
      }
    }
  }
}

TEST(GridSheet, FramesTheStartGreenAndTheGoalRed) {
  const GridNav grid = paper_grid(5);
  std::vector<uint8_t> rgb;
  int side = 0;
  ASSERT_TRUE(render_grid_sheet(grid, &rgb, &side).ok());
  const int pitch = kFrameSide + kSheetSeparator;
  // Start (0,0) is the bottom-left cell: the separator just left of its image.
  const Pixel start = at(rgb, side, 1, 4 * pitch + kSheetSeparator + 40);
  EXPECT_GT(start.g, 100);
  EXPECT_LT(start.r, 50);
  // Goal (3,4) is in the top row, fourth column: the separator above its image.
  const Pixel goal = at(rgb, side, kSheetSeparator + 3 * pitch + 40, 1);
  EXPECT_GT(goal.r, 150);
  EXPECT_LT(goal.g, 50);
  // An ordinary separator is grey.
  const Pixel plain = at(rgb, side, kSheetSeparator + 1 * pitch + 40, 2 * pitch + 1);
  EXPECT_EQ(plain.r, plain.g);
  EXPECT_EQ(plain.g, plain.b);
}

TEST(GridSheet, RefusesSheetsAboveThePixelLimit) {
  const int32_t largest = max_sheet_grid_size();
  EXPECT_EQ(largest, 81);
  EXPECT_LE(sheet_side(largest) * sheet_side(largest), kMaxSheetPixels);
  EXPECT_GT(sheet_side(largest + 1) * sheet_side(largest + 1), kMaxSheetPixels);
  std::vector<uint8_t> rgb;
  int side = 0;
  const Status status = render_grid_sheet(paper_grid(1000), &rgb, &side);
  EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
  EXPECT_TRUE(rgb.empty()) << "refused before allocating";
}

}  // namespace
}  // namespace rls::tools
