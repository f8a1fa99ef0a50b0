// The RGB canvas the sheets draw on (grid_sheet.h, first_person_sheet.h): filled rectangles,
// rings around a frame, and 84x84 grey frames, with the colours every sheet shares. For people;
// the agent never sees it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "runtime/environment.h"

namespace rls::tools {

struct Rgb {
  uint8_t r, g, b;
};
constexpr Rgb kSheetBackground = {160, 160, 160};
constexpr Rgb kSheetWall = {60, 60, 60};
constexpr Rgb kSheetStart = {0, 170, 0};
constexpr Rgb kSheetGoal = {220, 0, 0};

class SheetCanvas {
 public:
  // Takes *rgb over as a width x height picture, every pixel black.
  SheetCanvas(int width, int height, std::vector<uint8_t>* rgb) : width_(width), rgb_(rgb) {
    rgb_->assign(static_cast<size_t>(width) * static_cast<size_t>(height) * 3, 0);
  }
  void fill(int left, int top, int width, int height, Rgb colour) {
    for (int y = top; y < top + height; ++y) {
      uint8_t* row = rgb_->data() + (static_cast<size_t>(y) * width_ + left) * 3;
      for (int x = 0; x < width; ++x) {
        row[3 * x] = colour.r;
        row[3 * x + 1] = colour.g;
        row[3 * x + 2] = colour.b;
      }
    }
  }
  // A ring `thickness` wide just outside the rectangle.
  void ring(int left, int top, int width, int height, int thickness, Rgb colour) {
    fill(left - thickness, top - thickness, width + 2 * thickness, thickness, colour);
    fill(left - thickness, top + height, width + 2 * thickness, thickness, colour);
    fill(left - thickness, top, thickness, height, colour);
    fill(left + width, top, thickness, height, colour);
  }
  // An observation (kFrameBytes, row-major grey) with its top-left pixel at (left, top).
  void grey(int left, int top, const uint8_t* frame) {
    for (int row = 0; row < kFrameSide; ++row) {
      uint8_t* out = rgb_->data() + (static_cast<size_t>(top + row) * width_ + left) * 3;
      for (int col = 0; col < kFrameSide; ++col) {
        out[3 * col] = out[3 * col + 1] = out[3 * col + 2] = frame[row * kFrameSide + col];
      }
    }
  }

 private:
  int width_;
  std::vector<uint8_t>* rgb_;
};

}  // namespace rls::tools
