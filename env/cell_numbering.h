// The cell numbers the top-down tasks (the paper's grid, the maze) show on their frames and use as
// their states: number = (y + 1) + x * height, so (0,0) is 1 and numbers run up each column (the
// paper's Fig. 1), and the checks both make before placing the agent on a cell. Written once
// here; each task passes its own sides and its name for errors.
#pragma once

#include <cstdint>

#include "runtime/status.h"

namespace rls {

constexpr int32_t cell_number(int32_t x, int32_t y, int32_t height) {
  return (y + 1) + x * height;
}

// Inverse of cell_number; kOutOfRange ("TASK: cell N outside 1..W*H") unless number is in
// 1..width*height.
inline Status cell_position(const char* task, int32_t number, int32_t width, int32_t height,
                            int32_t* x, int32_t* y) {
  if (number < 1 || number > width * height) {
    return Status::Error(StatusCode::kOutOfRange, "%s: cell %d outside 1..%d", task, number,
                         width * height);
  }
  *x = (number - 1) / height;
  *y = (number - 1) % height;
  return Status::Ok();
}

// kOutOfRange ("TASK: (x,y) outside the WxH TASK") unless (x, y) is on the width x height map.
inline Status check_inside(const char* task, int32_t x, int32_t y, int32_t width, int32_t height) {
  if (x < 0 || y < 0 || x >= width || y >= height) {
    return Status::Error(StatusCode::kOutOfRange, "%s: (%d,%d) outside the %dx%d %s", task, x, y,
                         width, height, task);
  }
  return Status::Ok();
}

// The cell a state of a top-down task names (its state is its cell number); kOutOfRange ("TASK:
// state N is not a cell of 1..W*H") for any other number.
inline Status state_position(const char* task, int64_t state, int32_t width, int32_t height,
                             int32_t* x, int32_t* y) {
  if (state < 1 || state > static_cast<int64_t>(width) * height) {
    return Status::Error(StatusCode::kOutOfRange, "%s: state %lld is not a cell of 1..%d", task,
                         static_cast<long long>(state), width * height);
  }
  return cell_position(task, static_cast<int32_t>(state), width, height, x, y);
}

}  // namespace rls
