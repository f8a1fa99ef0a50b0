#include "env/first_person_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "runtime/environment.h"
#include "runtime/rng.h"
#include "tests/env/nav_test_maps.h"

namespace rls {
namespace {

using test_maps::parse_or_die;

// ---- The brute-force reference: march along the ray in small steps. ----

// The header's camera: heading h looks along kDir[h]; "right" is kDir[h + 1]; the ray of column
// c is dir + right * (2c + 1 - 84) / 84, whose forward component is 1, so the march parameter t
// is the perpendicular distance.
constexpr double kDir[4][2] = {{0, 1}, {1, 0}, {0, -1}, {-1, 0}};

struct March {
  double ox, oy, rx, ry;
  double x(double t) const { return ox + t * rx; }
  double y(double t) const { return oy + t * ry; }
  int32_t cell_x(double t) const { return static_cast<int32_t>(std::floor(x(t))); }
  int32_t cell_y(double t) const { return static_cast<int32_t>(std::floor(y(t))); }
};

March march_of(int32_t x, int32_t y, int32_t heading, int column) {
  const double camera = (2.0 * column + 1.0 - 84.0) / 84.0;
  const double* dir = kDir[heading];
  const double* right = kDir[(heading + 1) % 4];
  return {x + 0.5, y + 0.5, dir[0] + right[0] * camera, dir[1] + right[1] * camera};
}

// The closest the segment t in [0, t_end] passes to the point (px, py).
double clearance(const March& m, double t_end, double px, double py) {
  const double dx = px - m.ox;
  const double dy = py - m.oy;
  double t = (dx * m.rx + dy * m.ry) / (m.rx * m.rx + m.ry * m.ry);
  t = t < 0 ? 0 : t > t_end ? t_end : t;
  return std::hypot(m.x(t) - px, m.y(t) - py);
}

constexpr double kCoarse = 1e-3;  // march step in t (at most 1.42e-3 of a cell in space)
constexpr double kFine = 1e-5;    // refinement step within the last coarse step
constexpr double kCornerSkip = 1e-3;

// A ray passing at least kCornerSkip from every corner cuts each square it enters along a chord
// of at least 2 * kCornerSkip (a shorter chord cuts off a corner and passes within half its
// length of it), longer than a coarse step: no blocked cell (and no goal box) can be stepped
// over, so the first coarse sample inside one is in the first one hit.
struct Reference {
  double wall_low = 0;  // the wall's distance is in (wall_low, wall_low + kFine]
  int32_t block_x = 0;
  int32_t block_y = 0;
  bool east_west = false;
  int32_t face = 0;  // the side of the block the ray came in through, as a Heading
  double face_position = 0;
  double goal_low = -1;      // the box's entry in (goal_low, goal_low + kFine], or -1: none
  bool near_corner = false;  // within kCornerSkip of a cell corner: block and face not compared
  bool near_box_corner = false;
};

Reference march_reference(const NavMap& map, int32_t x, int32_t y, int32_t heading, int column) {
  const March m = march_of(x, y, heading, column);
  const double gx0 = map.goal_x + 0.25, gx1 = map.goal_x + 0.75;
  const double gy0 = map.goal_y + 0.25, gy1 = map.goal_y + 0.75;
  auto blocked = [&](double t) { return test_maps::is_wall(map, m.cell_x(t), m.cell_y(t)); };
  auto in_box = [&](double t) {
    return m.x(t) >= gx0 && m.x(t) <= gx1 && m.y(t) >= gy0 && m.y(t) <= gy1;
  };
  Reference ref;
  int64_t box_k = -1;
  int64_t k = 1;
  for (; !blocked(k * kCoarse); ++k) {
    if (box_k < 0 && in_box(k * kCoarse)) box_k = k;
    if (k > 200000) {
      ADD_FAILURE() << "the ray never met a wall";
      return ref;
    }
  }
  const double wall_end = k * kCoarse;
  for (int32_t i = -1; i <= map.width + 1; ++i) {
    for (int32_t j = -1; j <= map.height + 1; ++j) {
      if (clearance(m, wall_end, i, j) < kCornerSkip) ref.near_corner = true;
    }
  }
  const double box_corners[4][2] = {{gx0, gy0}, {gx0, gy1}, {gx1, gy0}, {gx1, gy1}};
  for (const auto& corner : box_corners) {
    if (clearance(m, wall_end, corner[0], corner[1]) < kCornerSkip) ref.near_box_corner = true;
  }
  if (ref.near_corner) {
    // The coarse march could have stepped over a corner's sliver: march finely from the start.
    int64_t f = 1;
    while (!blocked(f * 1e-4))
      ++f;
    ref.wall_low = (f - 1) * 1e-4;
    return ref;  // the caller compares the distance within 1e-4 only
  }
  const double base = (k - 1) * kCoarse;
  int64_t f = 1;
  while (!blocked(base + f * kFine) && f < 1000)
    ++f;
  const double low = base + (f - 1) * kFine;
  const double high = base + f * kFine;
  ref.wall_low = low;
  ref.block_x = m.cell_x(high);
  ref.block_y = m.cell_y(high);
  ref.east_west = m.cell_x(low) != m.cell_x(high);
  // Coming in eastwards is through the block's west side, and so on.
  if (ref.east_west) {
    ref.face = m.cell_x(high) > m.cell_x(low) ? kHeadingWest : kHeadingEast;
  } else {
    ref.face = m.cell_y(high) > m.cell_y(low) ? kHeadingSouth : kHeadingNorth;
  }
  const double mid = 0.5 * (low + high);
  const double along = ref.east_west ? m.y(mid) : m.x(mid);
  ref.face_position = along - std::floor(along);
  // Measured from the viewer's left: looking south at a north face, x grows to the left; looking
  // east at a west face, y does.
  if (ref.face == kHeadingNorth || ref.face == kHeadingWest) {
    ref.face_position = 1.0 - ref.face_position;
  }
  if (box_k > 0) {
    const double box_base = (box_k - 1) * kCoarse;
    int64_t g = 1;
    while (!in_box(box_base + g * kFine) && g < 1000)
      ++g;
    ref.goal_low = box_base + (g - 1) * kFine;
  }
  return ref;
}

TEST(FirstPersonView, RaysMatchABruteForceMarchOnRandomMaps) {
  Rng rng(2024, 7);
  int64_t rays = 0;
  int64_t skipped = 0;
  int64_t goal_rays = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const NavMap map = test_maps::random_nav_map(rng, 2, 8, 15 + 2 * trial);
    for (int32_t x = 0; x < map.width; ++x) {
      for (int32_t y = 0; y < map.height; ++y) {
        if (test_maps::is_wall(map, x, y)) continue;
        const bool in_goal = x == map.goal_x && y == map.goal_y;
        for (int32_t heading = 0; heading < 4; ++heading) {
          for (int column = 0; column < kFrameSide; ++column) {
            const ViewRay ray = cast_view_ray(map, x, y, heading, column);
            const Reference ref = march_reference(map, x, y, heading, column);
            ++rays;
            SCOPED_TRACE(testing::Message() << "trial " << trial << " cell " << x << "," << y
                                            << " heading " << heading << " column " << column);
            if (ref.near_corner) {
              ++skipped;
              EXPECT_NEAR(ray.wall_distance, ref.wall_low + 0.5e-4, 0.5e-4 + 1e-9);
              continue;
            }
            ASSERT_GE(ray.wall_distance, ref.wall_low - 1e-9);
            ASSERT_LE(ray.wall_distance, ref.wall_low + kFine + 1e-9);
            ASSERT_EQ(ray.block_x, ref.block_x);
            ASSERT_EQ(ray.block_y, ref.block_y);
            ASSERT_EQ(ray.east_west_face, ref.east_west);
            ASSERT_EQ(ray.face, ref.face);
            ASSERT_NEAR(ray.face_position, ref.face_position, 2 * kFine);
            // The goal box: standing in the goal cell the camera is inside it (not compared).
            if (in_goal || ref.near_box_corner) continue;
            if (ref.goal_low < 0) {
              ASSERT_EQ(ray.goal_distance, 0.0);
            } else {
              ++goal_rays;
              ASSERT_GE(ray.goal_distance, ref.goal_low - 1e-9);
              ASSERT_LE(ray.goal_distance, ref.goal_low + kFine + 1e-9);
            }
          }
        }
      }
    }
  }
  RecordProperty("rays", static_cast<int>(rays));
  RecordProperty("near_corner_rays", static_cast<int>(skipped));
  RecordProperty("goal_rays", static_cast<int>(goal_rays));
  EXPECT_GT(rays, 50000);
  EXPECT_GT(goal_rays, 500);
  // From a cell centre, ray slopes are odd/84: no ray passes within about 4e-3 of a corner.
  EXPECT_LT(skipped * 100, rays);
}

// ---- Hand-computed walls. ----

bool wall_pixel(uint8_t pixel) {
  return pixel != kViewCeiling && pixel != kViewFloor;
}

// Column `column` of `frame` is ceiling above row `first`, wall rows first..last (each the face's
// shade or a darker square of its tag), floor below.
void expect_column(const uint8_t* frame, int column, int first, int last, uint8_t shade) {
  for (int row = 0; row < kFrameSide; ++row) {
    const uint8_t pixel = frame[row * kFrameSide + column];
    SCOPED_TRACE(testing::Message() << "column " << column << " row " << row);
    if (row < first) {
      ASSERT_EQ(pixel, kViewCeiling);
    } else if (row > last) {
      ASSERT_EQ(pixel, kViewFloor);
    } else if (pixel != shade) {
      ASSERT_LT(pixel, shade);  // a dark square of the face's tag
      ASSERT_TRUE(wall_pixel(pixel));
    }
  }
}

// Floor x 1..3, y 1..3 inside a border of walls; start (2,1) facing north, goal (1,1) beside it
// (behind the view of every ray used below).
constexpr const char* kRoom3 =
    "#####\n"
    "#...#\n"
    "#...#\n"
    "#G^.#\n"
    "#####\n";

TEST(FirstPersonView, AWallHalfACellAwayFillsTheWholeFrame) {
  const NavMap map = parse_or_die(kRoom3);
  uint8_t frame[kFrameBytes];
  // Facing south from (2,1): the face y = 1 is 0.5 away, half-height 21 / 0.5 = 42 rows: rows
  // 0..83. Every ray meets block (2,0) (x = 2.5 +- 0.5 * 83/84 stays inside 2..3), a face across
  // y: shade 168 / (1 + 0.5/4) = 149.3 -> 149.
  render_first_person_view(map, 2, 1, kHeadingSouth, frame);
  for (int column = 0; column < kFrameSide; ++column)
    expect_column(frame, column, 0, 83, 149);
  // Facing east from (3,1): face x = 4 at 0.5, block (4,1), across x: 208 / 1.125 = 184.9 -> 185.
  render_first_person_view(map, 3, 1, kHeadingEast, frame);
  for (int column = 0; column < kFrameSide; ++column) {
    const ViewRay ray = cast_view_ray(map, 3, 1, kHeadingEast, column);
    EXPECT_EQ(ray.block_x, 4);
    EXPECT_EQ(ray.block_y, 1);
    EXPECT_TRUE(ray.east_west_face);
    expect_column(frame, column, 0, 83, 185);
  }
}

TEST(FirstPersonView, AWallTwoAndAHalfAwayCoversRowsThirtyFourToFortyNine) {
  const NavMap map = parse_or_die(kRoom3);
  uint8_t frame[kFrameBytes];
  // Facing north from (2,1) the face y = 4 is 2.5 away: half-height 21 / 2.5 = 8.4, so the
  // wall is r + 0.5 in [33.6, 50.4): rows 34..49; shade 168 / (1 + 2.5/4) = 103.4 -> 103.
  render_first_person_view(map, 2, 1, kHeadingNorth, frame);
  for (int column : {41, 42}) {
    const ViewRay ray = cast_view_ray(map, 2, 1, kHeadingNorth, column);
    EXPECT_DOUBLE_EQ(ray.wall_distance, 2.5);
    EXPECT_EQ(ray.block_x, 2);
    EXPECT_EQ(ray.block_y, 4);
    expect_column(frame, column, 34, 49, 103);
  }
  // Columns 17..66 (|2c + 1 - 84| / 84 <= 0.6, x = 2.5 + 2.5 * camera in 1..4) meet that face;
  // the others meet a side wall nearer, so taller.
  for (int column = 0; column < kFrameSide; ++column) {
    int wall_rows = 0;
    for (int row = 0; row < kFrameSide; ++row)
      wall_rows += wall_pixel(frame[row * kFrameSide + column]) ? 1 : 0;
    if (column >= 17 && column <= 66) {
      EXPECT_EQ(wall_rows, 16) << column;
    } else {
      EXPECT_GE(wall_rows, 16) << column;
    }
  }
  for (int i = 0; i < kFrameBytes; ++i)
    ASSERT_NE(frame[i], kViewGoal) << i;
}

TEST(FirstPersonView, AFlatWallAheadHasTheSameExtentInEveryColumn) {
  // Floor x 1..11, y 1..5. From (6, y) facing north the face y = 6 is d = 5.5 - y away; every
  // ray meets it (its sideways offset d * 83/84 < 5.5) at perpendicular distance d, so with no
  // fish-eye every column is the same. Rows by hand from r + 0.5 in [42 - 21/d, 42 + 21/d), and
  // shades 168 / (1 + d/4) rounded.
  const NavMap map = parse_or_die(
      "#############\n"
      "#...........#\n"
      "#...........#\n"
      "#...........#\n"
      "#...........#\n"
      "#G....^.....#\n"
      "#############\n");
  const struct {
    int32_t y;
    double d;
    int first, last;
    uint8_t shade;
  } cases[] = {{1, 4.5, 37, 46, 79},
               {2, 3.5, 36, 47, 90},
               {3, 2.5, 34, 49, 103},
               {4, 1.5, 28, 55, 122},
               {5, 0.5, 0, 83, 149}};
  uint8_t frame[kFrameBytes];
  for (const auto& c : cases) {
    SCOPED_TRACE(testing::Message() << "d = " << c.d);
    render_first_person_view(map, 6, c.y, kHeadingNorth, frame);
    for (int column = 0; column < kFrameSide; ++column) {
      const ViewRay ray = cast_view_ray(map, 6, c.y, kHeadingNorth, column);
      EXPECT_DOUBLE_EQ(ray.wall_distance, c.d) << column;
      EXPECT_EQ(ray.block_y, 6) << column;
      EXPECT_FALSE(ray.east_west_face) << column;
      expect_column(frame, column, c.first, c.last, c.shade);
    }
  }
}

// ---- The goal box. ----

// A corridor x = 1 from the start (1,1) up to the goal (1,5), and a detour on the right. With
// (1,4) floor the goal is in plain sight; with it a wall, the box is hidden.
constexpr const char* kCorridorOpen =
    "#####\n"
    "#G..#\n"
    "#.#.#\n"
    "#.#.#\n"
    "#.#.#\n"
    "#^..#\n"
    "#####\n";
constexpr const char* kCorridorBlocked =
    "#####\n"
    "#G..#\n"
    "###.#\n"
    "#.#.#\n"
    "#.#.#\n"
    "#^..#\n"
    "#####\n";

TEST(FirstPersonView, TheGoalBoxIsSeenDownACorridorAndHiddenByAWall) {
  uint8_t frame[kFrameBytes];
  {
    const NavMap map = parse_or_die(kCorridorOpen);
    render_first_person_view(map, 1, 1, kHeadingNorth, frame);
    // The box's front face y = 5.25 is 3.75 ahead and x 1.25..1.75: the rays with
    // |camera| <= 0.25 / 3.75, i.e. |2c + 1 - 84| <= 5.6, columns 39..44, enter it there.
    // Its rows: top 42 - 42 * (0.7 - 0.5) / 3.75 = 39.76, bottom 42 + 21 / 3.75 = 47.6, so rows
    // 40..47 are kViewGoal.
    for (int column = 0; column < kFrameSide; ++column) {
      const ViewRay ray = cast_view_ray(map, 1, 1, kHeadingNorth, column);
      const bool sees = column >= 39 && column <= 44;
      if (sees) {
        EXPECT_DOUBLE_EQ(ray.goal_distance, 3.75) << column;
      } else {
        EXPECT_EQ(ray.goal_distance, 0.0) << column;
      }
      for (int row = 0; row < kFrameSide; ++row) {
        const bool goal = sees && row >= 40 && row <= 47;
        EXPECT_EQ(frame[row * kFrameSide + column] == kViewGoal, goal)
            << "column " << column << " row " << row;
      }
    }
  }
  {
    const NavMap map = parse_or_die(kCorridorBlocked);
    for (int32_t heading = 0; heading < 4; ++heading) {
      render_first_person_view(map, 1, 1, heading, frame);
      for (int column = 0; column < kFrameSide; ++column)
        EXPECT_EQ(cast_view_ray(map, 1, 1, heading, column).goal_distance, 0.0);
      for (int i = 0; i < kFrameBytes; ++i)
        ASSERT_NE(frame[i], kViewGoal) << "heading " << heading << " pixel " << i;
    }
  }
}

TEST(FirstPersonView, EveryFaceOfEveryBlockHasItsOwnTag) {
  EXPECT_GT(kViewGoal, kViewWallEastWest);
  EXPECT_GT(kViewGoal, kViewWallNorthSouth);
  std::set<uint32_t> tags;
  for (int32_t x = -1; x <= NavMap::kMaxSide; ++x) {
    for (int32_t y = -1; y <= NavMap::kMaxSide; ++y) {
      for (int32_t face = 0; face < 4; ++face) {
        const uint32_t tag = view_face_tag(x, y, face);
        ASSERT_EQ(tag & 1u, 1u);
        ASSERT_LT(tag, 1u << 16);
        ASSERT_TRUE(tags.insert(tag).second) << x << "," << y << " face " << face;
      }
    }
  }
}

// Facing a wall 0.5 away, one block fills the view: the face spans rows 0..83 (height
// (r + 0.5) / 84 down from its top) and, at lateral offset 0.5 * camera, the face's left edge as
// the viewer sees it is camera -1 and its right edge +1. So the tag square (row tr, column tc) as
// the viewer sees it, whose centre is at 0.2 + (tc + 0.5) * 0.15 across from the left and
// 0.25 + (tr + 0.5) * 0.125 down, is drawn at column (84 * camera + 83) / 2 with camera =
// 2 * across - 1, and row 84 * down - 0.5 (both rounded to the nearest pixel).
TEST(FirstPersonView, TagsReadAsTheHeaderSaysFromInFrontOfEachFace) {
  const NavMap map = parse_or_die(kRoom3);
  const struct {
    int32_t x, y, heading;  // the camera
    int32_t block_x, block_y, face;
    uint8_t shade;  // 168 / 1.125 = 149.3, 208 / 1.125 = 184.9
  } cases[] = {{2, 3, kHeadingNorth, 2, 4, kHeadingSouth, 149},
               {2, 1, kHeadingSouth, 2, 0, kHeadingNorth, 149},
               {3, 2, kHeadingEast, 4, 2, kHeadingWest, 185},
               {1, 2, kHeadingWest, 0, 2, kHeadingEast, 185},
               {3, 3, kHeadingEast, 4, 3, kHeadingWest, 185}};
  uint8_t frame[kFrameBytes];
  for (const auto& c : cases) {
    render_first_person_view(map, c.x, c.y, c.heading, frame);
    const uint32_t tag = view_face_tag(c.block_x, c.block_y, c.face);
    uint32_t seen = 0;
    for (int tr = 0; tr < 4; ++tr) {
      for (int tc = 0; tc < 4; ++tc) {
        const double across = 0.2 + (tc + 0.5) * 0.15;
        const double down = 0.25 + (tr + 0.5) * 0.125;
        const int column = static_cast<int>(std::lround((84 * (2 * across - 1) + 83) / 2));
        const int row = static_cast<int>(std::lround(84 * down - 0.5));
        const uint8_t pixel = frame[row * kFrameSide + column];
        EXPECT_TRUE(pixel == c.shade || pixel == c.shade / 3) << int{pixel};
        if (pixel != c.shade) seen |= 1u << (4 * tr + tc);
      }
    }
    EXPECT_EQ(seen & 1u, 1u) << "facing " << c.heading << ": the top-left square is light";
    EXPECT_EQ(seen, tag) << "facing " << c.heading << std::hex << ": read 0x" << seen
                         << ", the tag is 0x" << tag;
  }
}

TEST(FirstPersonView, RenderingIsDeterministicAndWritesEveryPixel) {
  Rng rng(77, 1);
  std::vector<uint8_t> a(kFrameBytes);
  std::vector<uint8_t> b(kFrameBytes);
  for (int trial = 0; trial < 20; ++trial) {
    const NavMap map = test_maps::random_nav_map(rng, 2, 16, 25);
    for (int32_t heading = 0; heading < 4; ++heading) {
      std::memset(a.data(), 0xAA, a.size());
      std::memset(b.data(), 0x55, b.size());
      render_first_person_view(map, map.start_x, map.start_y, heading, a.data());
      render_first_person_view(map, map.start_x, map.start_y, heading, b.data());
      ASSERT_EQ(a, b) << "trial " << trial << " heading " << heading;
    }
  }
}

}  // namespace
}  // namespace rls
