#include "tools/common/first_person_sheet.h"

#include <map>
#include <string>

#include "env/first_person_view.h"
#include "runtime/environment.h"
#include "tools/common/grid_sheet.h"
#include "tools/common/sheet_canvas.h"

namespace rls::tools {
namespace {

constexpr Rgb kFloor = {236, 236, 236};
constexpr Rgb kRoute = {40, 90, 230};

constexpr int kGap = kSheetSeparator;
// One floor cell of the views panel: 2 x 2 views with a gap around each.
constexpr int kCellPitch = 2 * kFrameSide + 3 * kGap;
// The map panel's cells.
constexpr int kMapCell = 40;

// Top-left pixel of heading h's view of cell (x, y) in the views panel starting at `left`.
void view_origin(const NavMap& map, int left, int32_t x, int32_t y, int32_t heading, int* px,
                 int* py) {
  // Clockwise from the top left: north, east, south, west.
  static const int kColumn[kHeadingCount] = {0, 1, 1, 0};
  static const int kRow[kHeadingCount] = {0, 0, 1, 1};
  *px = left + x * kCellPitch + kGap + kColumn[heading] * (kFrameSide + kGap);
  *py = (map.height - 1 - y) * kCellPitch + kGap + kRow[heading] * (kFrameSide + kGap);
}

}  // namespace

Status render_first_person_sheet(const FirstPersonMaze& maze, const FirstPersonTeacher& teacher,
                                 SheetImage* out) {
  const NavMap& map = maze.map();
  const int map_width = map.width * kMapCell + 2 * kGap;
  const uint64_t views_width = static_cast<uint64_t>(map.width) * kCellPitch;
  const uint64_t height = static_cast<uint64_t>(map.height) * kCellPitch;
  const uint64_t width = static_cast<uint64_t>(map_width) + views_width;
  if (width * height > kMaxSheetPixels) {
    return Status::Error(StatusCode::kOutOfRange,
                         "a %dx%d map's sheet is %s pixels, over the %s limit", map.width,
                         map.height, grouped(width * height).text, grouped(kMaxSheetPixels).text);
  }
  if (teacher.route_length() < 0) {
    return Status::Error(StatusCode::kFailedPrecondition, "sheet: the teacher is not bound");
  }
  out->width = static_cast<int>(width);
  out->height = static_cast<int>(height);
  SheetCanvas canvas(out->width, out->height, &out->rgb);
  canvas.fill(0, 0, out->width, out->height, kSheetBackground);

  // The map panel, top-aligned.
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      const Rgb colour = map.blocked(x, y) ? kSheetWall : kFloor;
      canvas.fill(kGap + x * kMapCell, kGap + (map.height - 1 - y) * kMapCell, kMapCell, kMapCell,
                  colour);
    }
  }
  auto map_mark = [&](int32_t x, int32_t y, int size, Rgb colour) {
    const int inset = (kMapCell - size) / 2;
    canvas.fill(kGap + x * kMapCell + inset, kGap + (map.height - 1 - y) * kMapCell + inset, size,
                size, colour);
  };

  // The views panel.
  const int views_left = map_width;
  uint8_t frame[kFrameBytes];
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      if (map.blocked(x, y)) {
        canvas.fill(views_left + x * kCellPitch, (map.height - 1 - y) * kCellPitch, kCellPitch,
                    kCellPitch, kSheetWall);
        continue;
      }
      for (int32_t heading = 0; heading < kHeadingCount; ++heading) {
        render_first_person_view(map, x, y, heading, maze.wall_tags(), frame);
        int px = 0, py = 0;
        view_origin(map, views_left, x, y, heading, &px, &py);
        canvas.grey(px, py, frame);
        if (x == map.goal_x && y == map.goal_y)
          canvas.ring(px, py, kFrameSide, kFrameSide, 2, kSheetGoal);
      }
    }
  }

  // The teacher's route: each state it passes through, on both panels.
  int32_t x = map.start_x, y = map.start_y, heading = map.start_heading;
  for (int32_t step = 0; step <= teacher.route_length(); ++step) {
    const bool start = step == 0;
    int px = 0, py = 0;
    view_origin(map, views_left, x, y, heading, &px, &py);
    if (!(x == map.goal_x && y == map.goal_y)) {
      canvas.ring(px, py, kFrameSide, kFrameSide, 2, start ? kSheetStart : kRoute);
    }
    map_mark(x, y, kMapCell / 3, kRoute);
    const int action = teacher.action(x, y, heading);
    if (action < 0) break;
    if (action == kTurnLeft) heading = (heading + kHeadingCount - 1) % kHeadingCount;
    if (action == kTurnRight) heading = (heading + 1) % kHeadingCount;
    if (action == kMoveForward) step_along(heading, x, y, &x, &y);
  }
  map_mark(map.start_x, map.start_y, kMapCell - 6, kSheetStart);
  map_mark(map.goal_x, map.goal_y, kMapCell - 6, kSheetGoal);
  return Status::Ok();
}

Status measure_view_aliasing(const FirstPersonMaze& maze, const FirstPersonTeacher& teacher,
                             ViewAliasing* out) {
  if (teacher.route_length() < 0) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "view aliasing: the teacher is not bound");
  }
  const NavMap& map = maze.map();
  // Each view's bytes -> the teacher's actions of the states that show it.
  std::map<std::string, std::vector<int>> actions_by_view;
  std::string frame(kFrameBytes, '\0');
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      if (map.blocked(x, y)) continue;
      for (int32_t heading = 0; heading < kHeadingCount; ++heading) {
        render_first_person_view(map, x, y, heading, maze.wall_tags(),
                                 reinterpret_cast<uint8_t*>(&frame[0]));
        actions_by_view[frame].push_back(teacher.action(x, y, heading));
      }
    }
  }
  ViewAliasing a;
  for (const auto& [view, actions] : actions_by_view) {
    a.states += static_cast<int32_t>(actions.size());
    if (actions.size() < 2) continue;
    a.shared += static_cast<int32_t>(actions.size());
    for (const int action : actions) {
      if (action != actions.front()) {
        a.conflicting += static_cast<int32_t>(actions.size());
        break;
      }
    }
  }
  a.distinct = static_cast<int32_t>(actions_by_view.size());
  *out = a;
  return Status::Ok();
}

}  // namespace rls::tools
