#include "env/first_person_view.h"

#include <cmath>

#include "runtime/environment.h"

namespace rls {
namespace {

constexpr double kHorizon = kFrameSide / 2.0;
// Half the frame over the tangent of half the 90-degree field of view: a wall one unit high at
// distance d is 2 * kFocal * 0.5 / d = 42 / d rows tall.
constexpr double kFocal = kFrameSide / 2.0;
constexpr int kTagSide = 4;

struct Vector {
  double x;
  double y;
};

Vector heading_vector(int32_t heading) {
  switch (heading & 3) {
    case kHeadingNorth:
      return {0.0, 1.0};
    case kHeadingEast:
      return {1.0, 0.0};
    case kHeadingSouth:
      return {0.0, -1.0};
    default:
      return {-1.0, 0.0};
  }
}

// Entry distance of the ray (origin o, direction d) into the axis-aligned box, or 0 when it misses
// or starts inside. Neither direction component is ever 0 (see cast_view_ray).
double box_entry(Vector o, Vector d, double x0, double x1, double y0, double y1) {
  double tx0 = (x0 - o.x) / d.x;
  double tx1 = (x1 - o.x) / d.x;
  if (tx0 > tx1) {
    const double swap = tx0;
    tx0 = tx1;
    tx1 = swap;
  }
  double ty0 = (y0 - o.y) / d.y;
  double ty1 = (y1 - o.y) / d.y;
  if (ty0 > ty1) {
    const double swap = ty0;
    ty0 = ty1;
    ty1 = swap;
  }
  const double enter = tx0 > ty0 ? tx0 : ty0;
  const double leave = tx1 < ty1 ? tx1 : ty1;
  if (leave < enter || enter <= 0.0) return 0.0;
  return enter;
}

uint8_t shade(uint8_t base, double distance) {
  const double value = static_cast<double>(base) / (1.0 + distance / 4.0);
  return static_cast<uint8_t>(value + 0.5);
}

}  // namespace

uint32_t view_face_tag(int32_t x, int32_t y, int32_t face) {
  const uint32_t id = (static_cast<uint32_t>(x + 1) * 66u + static_cast<uint32_t>(y + 1)) * 4u +
                      static_cast<uint32_t>(face & 3);
  return 1u | ((id & 0x7fffu) << 1);
}

ViewRay cast_view_ray(const NavMap& map, int32_t x, int32_t y, int32_t heading, int column) {
  const Vector dir = heading_vector(heading);
  const Vector right = heading_vector(heading + 1);
  // Never 0: 2c + 1 - 84 is odd. So each ray has both components non-zero.
  const double camera = static_cast<double>(2 * column + 1 - kFrameSide) / kFrameSide;
  const Vector ray = {dir.x + right.x * camera, dir.y + right.y * camera};
  const Vector origin = {x + 0.5, y + 0.5};
  const double delta_x = std::fabs(1.0 / ray.x);
  const double delta_y = std::fabs(1.0 / ray.y);
  const int32_t step_x = ray.x < 0 ? -1 : 1;
  const int32_t step_y = ray.y < 0 ? -1 : 1;
  // From a cell's centre the first edge is half a cell away along each axis.
  double side_x = 0.5 * delta_x;
  double side_y = 0.5 * delta_y;
  int32_t cell_x = x;
  int32_t cell_y = y;
  bool east_west = false;
  // Outside the map is wall, so a ray stops within width + height edges.
  for (;;) {
    if (side_x < side_y) {
      side_x += delta_x;
      cell_x += step_x;
      east_west = true;
    } else {
      side_y += delta_y;
      cell_y += step_y;
      east_west = false;
    }
    if (map.blocked(cell_x, cell_y)) break;
  }
  ViewRay hit;
  hit.wall_distance = east_west ? side_x - delta_x : side_y - delta_y;
  hit.east_west_face = east_west;
  // A ray going east meets the block's west side, and so on.
  hit.face = east_west ? (step_x > 0 ? kHeadingWest : kHeadingEast)
                       : (step_y > 0 ? kHeadingSouth : kHeadingNorth);
  const double along =
      east_west ? origin.y + hit.wall_distance * ray.y : origin.x + hit.wall_distance * ray.x;
  // Measured from the viewer's left: a north face is seen looking south, so x grows to the
  // viewer's left there, and a west face is seen looking east, so y does.
  hit.face_position = along - std::floor(along);
  if (hit.face == kHeadingNorth || hit.face == kHeadingWest)
    hit.face_position = 1.0 - hit.face_position;
  hit.block_x = cell_x;
  hit.block_y = cell_y;
  const double goal = box_entry(origin, ray, map.goal_x + kViewGoalLow, map.goal_x + kViewGoalHigh,
                                map.goal_y + kViewGoalLow, map.goal_y + kViewGoalHigh);
  hit.goal_distance = goal > 0.0 && goal < hit.wall_distance ? goal : 0.0;
  return hit;
}

void render_first_person_view(const NavMap& map, int32_t x, int32_t y, int32_t heading,
                              bool wall_tags, uint8_t* frame) {
  for (int column = 0; column < kFrameSide; ++column) {
    const ViewRay ray = cast_view_ray(map, x, y, heading, column);
    const double half = kFocal * 0.5 / ray.wall_distance;
    const double top = kHorizon - half;
    const double bottom = kHorizon + half;
    const uint8_t wall =
        shade(ray.east_west_face ? kViewWallEastWest : kViewWallNorthSouth, ray.wall_distance);
    const uint8_t dark = static_cast<uint8_t>(wall / 3);
    const uint32_t tag = view_face_tag(ray.block_x, ray.block_y, ray.face);
    // The tag's column at this ray, or -1 outside the tag.
    int tag_column = -1;
    if (wall_tags && ray.face_position >= kViewTagLeft && ray.face_position < kViewTagRight) {
      tag_column = static_cast<int>((ray.face_position - kViewTagLeft) * kTagSide /
                                    (kViewTagRight - kViewTagLeft));
      if (tag_column >= kTagSide) tag_column = kTagSide - 1;
    }
    double goal_top = 0.0;
    double goal_bottom = 0.0;
    if (ray.goal_distance > 0.0) {
      goal_top = kHorizon - kFocal * (kViewGoalHeight - 0.5) / ray.goal_distance;
      goal_bottom = kHorizon + kFocal * 0.5 / ray.goal_distance;
    }
    for (int row = 0; row < kFrameSide; ++row) {
      const double centre = row + 0.5;
      uint8_t pixel = 0;
      if (ray.goal_distance > 0.0 && centre >= goal_top && centre < goal_bottom) {
        pixel = kViewGoal;
      } else if (centre < top) {
        pixel = kViewCeiling;
      } else if (centre >= bottom) {
        pixel = kViewFloor;
      } else {
        const double height = (centre - top) / (bottom - top);
        pixel = wall;
        if (tag_column >= 0 && height >= kViewTagTop && height < kViewTagBottom) {
          int tag_row =
              static_cast<int>((height - kViewTagTop) * kTagSide / (kViewTagBottom - kViewTagTop));
          if (tag_row >= kTagSide) tag_row = kTagSide - 1;
          if ((tag >> (tag_row * kTagSide + tag_column)) & 1u) pixel = dark;
        }
      }
      frame[row * kFrameSide + column] = pixel;
    }
  }
}

}  // namespace rls
