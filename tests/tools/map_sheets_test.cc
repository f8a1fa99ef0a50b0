// The pictures of the tasks beyond the grid: the maze's sheet (every floor cell's frame where the
// cell is, walls dark) and the first-person sheet (every view, four a cell, clockwise from the top
// left facing north, east, south and west; the teacher's route framed in blue, its start green).
// Each picture is checked against the environments' own rendering, pixel by pixel.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

#include "env/builtin_maps.h"
#include "env/first_person_view.h"
#include "env/maze.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "tools/common/first_person_sheet.h"
#include "tools/common/grid_sheet.h"

namespace rls::tools {
namespace {

struct Pixel {
  uint8_t r, g, b;
  bool operator==(const Pixel& o) const { return r == o.r && g == o.g && b == o.b; }
};

Pixel at(const std::vector<uint8_t>& rgb, int width, int x, int y) {
  const uint8_t* p = &rgb[(size_t(y) * width + x) * 3];
  return {p[0], p[1], p[2]};
}

NavMap builtin(const char* name) {
  NavMap map;
  const BuiltinMap* b = find_builtin_map(name);
  EXPECT_NE(b, nullptr);
  EXPECT_TRUE(parse_nav_map(b->text, std::strlen(b->text), &map, nullptr).ok());
  return map;
}

bool same_frame(const std::vector<uint8_t>& rgb, int width, int left, int top,
                const uint8_t* frame) {
  for (int row = 0; row < kFrameSide; ++row) {
    for (int col = 0; col < kFrameSide; ++col) {
      const uint8_t v = frame[row * kFrameSide + col];
      if (!(at(rgb, width, left + col, top + row) == Pixel{v, v, v})) return false;
    }
  }
  return true;
}

TEST(MazeSheet, DrawsEveryFloorCellsFrameWhereTheCellIs) {
  auto maze = std::make_unique<Maze>();
  ASSERT_TRUE(Maze::create(builtin("rooms3"), maze.get()).ok());
  std::vector<uint8_t> rgb;
  int width = 0, height = 0;
  ASSERT_TRUE(render_maze_sheet(*maze, &rgb, &width, &height).ok());
  const int pitch = kFrameSide + kSheetSeparator;
  ASSERT_EQ(width, 7 * pitch + kSheetSeparator);
  ASSERT_EQ(height, 7 * pitch + kSheetSeparator);
  uint8_t frame[kFrameBytes];
  for (int32_t x = 0; x < 7; ++x) {
    for (int32_t y = 0; y < 7; ++y) {
      const int left = kSheetSeparator + x * pitch;
      const int top = kSheetSeparator + (6 - y) * pitch;
      if (maze->blocked(x, y)) {
        EXPECT_EQ(at(rgb, width, left + 40, top + 40), (Pixel{60, 60, 60})) << x << "," << y;
        continue;
      }
      ASSERT_TRUE(maze->place(x, y).ok());
      maze->observe(frame);
      EXPECT_TRUE(same_frame(rgb, width, left, top, frame)) << "cell (" << x << "," << y << ")";
    }
  }
  // The start (1,1) framed green just left of its frame, the goal (5,5) red.
  EXPECT_EQ(at(rgb, width, kSheetSeparator + pitch - 1, kSheetSeparator + 5 * pitch + 40),
            (Pixel{0, 170, 0}));
  EXPECT_EQ(at(rgb, width, kSheetSeparator + 5 * pitch - 1, kSheetSeparator + pitch + 40),
            (Pixel{220, 0, 0}));
}

TEST(FirstPersonSheet, DrawsEveryViewClockwiseAndFramesTheTeachersRoute) {
  const NavMap map = builtin("rooms3");
  auto maze = std::make_unique<FirstPersonMaze>();
  ASSERT_TRUE(FirstPersonMaze::create(map, maze.get()).ok());
  Plan plan;
  FirstPersonTeacher::plan(map, plan);
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  Arena arena(region.data(), region.size());
  FirstPersonTeacher teacher;
  ASSERT_TRUE(teacher.bind(*maze, arena).ok());
  SheetImage sheet;
  ASSERT_TRUE(render_first_person_sheet(*maze, teacher, &sheet).ok());
  // The views panel starts after the map panel (40-pixel cells and a gap each side); a floor
  // cell holds 2 x 2 views with a gap around each.
  const int views_left = 7 * 40 + 2 * kSheetSeparator;
  const int cell_pitch = 2 * kFrameSide + 3 * kSheetSeparator;
  ASSERT_EQ(sheet.width, views_left + 7 * cell_pitch);
  ASSERT_EQ(sheet.height, 7 * cell_pitch);
  const int column_of[4] = {0, 1, 1, 0};  // N top left, E top right, S bottom right, W bottom left
  const int row_of[4] = {0, 0, 1, 1};
  uint8_t frame[kFrameBytes];
  int floor_views = 0;
  for (int32_t x = 0; x < 7; ++x) {
    for (int32_t y = 0; y < 7; ++y) {
      if (map.blocked(x, y)) continue;
      for (int32_t h = 0; h < 4; ++h) {
        render_first_person_view(map, x, y, h, frame);
        const int left = views_left + x * cell_pitch + kSheetSeparator +
                         column_of[h] * (kFrameSide + kSheetSeparator);
        const int top =
            (6 - y) * cell_pitch + kSheetSeparator + row_of[h] * (kFrameSide + kSheetSeparator);
        EXPECT_TRUE(same_frame(sheet.rgb, sheet.width, left, top, frame))
            << "(" << x << "," << y << ") heading " << h;
        ++floor_views;
      }
    }
  }
  EXPECT_EQ(floor_views, maze->state_count());
  // Walk the route by hand from the start (1,1) facing north: its views are framed, the first
  // green, and a view off the route is not.
  auto ring = [&](int32_t x, int32_t y, int32_t h) {
    const int left = views_left + x * cell_pitch + kSheetSeparator +
                     column_of[h] * (kFrameSide + kSheetSeparator);
    const int top =
        (6 - y) * cell_pitch + kSheetSeparator + row_of[h] * (kFrameSide + kSheetSeparator);
    return at(sheet.rgb, sheet.width, left - 1, top + 40);
  };
  EXPECT_EQ(ring(1, 1, kHeadingNorth), (Pixel{0, 170, 0}));
  EXPECT_EQ(ring(1, 2, kHeadingNorth), (Pixel{40, 90, 230}));  // forward up the first corridor
  EXPECT_EQ(ring(1, 3, kHeadingEast), (Pixel{40, 90, 230}));   // the turn right at its top
  EXPECT_EQ(ring(1, 1, kHeadingSouth), (Pixel{160, 160, 160}));
}

// The aliasing count against a second count made here: states grouped by a pairwise comparison of
// their views (quadratic, no map), a group conflicting when two of its states' teacher actions
// differ.
ViewAliasing count_by_pairs(const FirstPersonMaze& maze, const FirstPersonTeacher& teacher) {
  const NavMap& map = maze.map();
  struct State {
    std::vector<uint8_t> view;
    int action;
  };
  std::vector<State> states;
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      if (map.blocked(x, y)) continue;
      for (int32_t h = 0; h < 4; ++h) {
        State s{std::vector<uint8_t>(kFrameBytes), teacher.action(x, y, h)};
        render_first_person_view(map, x, y, h, maze.wall_tags(), s.view.data());
        states.push_back(std::move(s));
      }
    }
  }
  ViewAliasing a;
  a.states = static_cast<int32_t>(states.size());
  for (size_t i = 0; i < states.size(); ++i) {
    bool first_of_its_view = true;
    bool shares = false;
    bool conflicts = false;
    for (size_t j = 0; j < states.size(); ++j) {
      if (i == j || states[i].view != states[j].view) continue;
      shares = true;
      if (j < i) first_of_its_view = false;
      // Conflicting: some two states of the group act differently.
      for (size_t k = 0; k < states.size(); ++k) {
        if (states[k].view == states[i].view && states[k].action != states[i].action) {
          conflicts = true;
        }
      }
    }
    a.distinct += first_of_its_view ? 1 : 0;
    a.shared += shares ? 1 : 0;
    a.conflicting += conflicts ? 1 : 0;
  }
  return a;
}

TEST(FirstPersonSheet, CountsStatesThatShareAViewWithAndWithoutTheWallTags) {
  const NavMap map = builtin("rooms3");
  for (const bool tags : {true, false}) {
    auto maze = std::make_unique<FirstPersonMaze>();
    ASSERT_TRUE(FirstPersonMaze::create(map, tags, maze.get()).ok());
    Plan plan;
    FirstPersonTeacher::plan(map, plan);
    std::vector<uint8_t> region(plan.total_bytes() + 64);
    Arena arena(region.data(), region.size());
    FirstPersonTeacher teacher;
    ASSERT_TRUE(teacher.bind(*maze, arena).ok());
    ViewAliasing measured;
    ASSERT_TRUE(measure_view_aliasing(*maze, teacher, &measured).ok());
    const ViewAliasing expected = count_by_pairs(*maze, teacher);
    EXPECT_EQ(measured.states, 68);
    EXPECT_EQ(measured.distinct, expected.distinct) << "tags " << tags;
    EXPECT_EQ(measured.shared, expected.shared) << "tags " << tags;
    EXPECT_EQ(measured.conflicting, expected.conflicting) << "tags " << tags;
    if (tags) {
      EXPECT_EQ(measured.distinct, 68);  // the tags' purpose: every view its own
    } else {
      EXPECT_GT(measured.conflicting, 0);  // plain walls repeat along the corridors
    }
  }
}

TEST(FirstPersonSheet, RefusesAMapWhosePictureIsTooLarge) {
  NavMap map;
  map.width = 64;
  map.height = 64;
  map.goal_x = 63;
  map.goal_y = 63;
  auto maze = std::make_unique<FirstPersonMaze>();
  ASSERT_TRUE(FirstPersonMaze::create(map, maze.get()).ok());
  FirstPersonTeacher teacher;  // never bound: the size is refused first
  SheetImage sheet;
  EXPECT_EQ(render_first_person_sheet(*maze, teacher, &sheet).code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace rls::tools
