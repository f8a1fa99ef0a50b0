// The first-person view: what a robot standing at the centre of a map cell sees when it faces one
// of the four headings, drawn into an 84x84 greyscale frame by a raycaster (one ray per column,
// walls found by stepping cell edge to cell edge, the DDA of Wolfenstein-style engines).
//
// - Camera: at (x + 0.5, y + 0.5), eye height half a wall, 90 degrees of view across and up/down
//   (camera plane of length 1, so the ray of column c is dir + right * (2c + 1 - 84) / 84 and its
//   parameter t is the perpendicular distance: no fish-eye).
// - A wall at perpendicular distance d spans rows 42 - 21/d .. 42 + 21/d (a wall one cell high):
//   the pixel of row r is wall when its centre r + 0.5 lies in that span.
// - Shading: faces across x (east/west faces) kViewWallEastWest, faces across y
// kViewWallNorthSouth,
//   each times 1 / (1 + d / 4). Ceiling and floor are flat greys of their own.
// - Tags: every wall face carries a fiducial tag (as robots localise by AprilTags): a 4 x 4 grid
//   of dark and light squares in the middle of the face whose top-left square is always dark and
//   whose other 15 encode the face (its block and side), so no two faces of a map look alike. The
//   corridors of a maze look alike from many places where the teacher acts differently: with
//   plain walls, or with 8 patterns per block, one frame cannot tell them apart (measured on the
//   3x3-cell maze: 31 of its 68 states share their view with another, 29 of them with one where
//   the teacher acts differently, and shaped DQN learned nothing in 60 epochs). With the tags
//   every state of the built-in maps has a view of its own (tests/env measure it).
// - The goal: a white box (kViewGoal, brighter than every wall) standing in the goal cell, half a
//   cell wide and 0.7 of a wall high, drawn where its front face is nearer than the wall behind it.
//
// Plain scalar double arithmetic with no contraction (the env library's flags), so the bytes are
// the same on every architecture.
#pragma once

#include <cstdint>

#include "env/nav_map.h"

namespace rls {

constexpr uint8_t kViewCeiling = 56;
constexpr uint8_t kViewFloor = 104;
constexpr uint8_t kViewWallEastWest = 208;
constexpr uint8_t kViewWallNorthSouth = 168;
constexpr uint8_t kViewGoal = 255;

// The goal box, in cell units from the goal cell's lower-left corner.
constexpr double kViewGoalLow = 0.25;
constexpr double kViewGoalHigh = 0.75;
constexpr double kViewGoalHeight = 0.7;

// The 16-bit tag on side `face` (a Heading: the side of the block it faces) of wall block (x, y),
// x and y in -1..NavMap::kMaxSide (blocks just outside the map have tags too). Bit 0 (the top-left
// square) is always set; bits 1..15 are ((x + 1) * 66 + (y + 1)) * 4 + face. Square (row r,
// column c) of the tag is dark when bit 4r + c is set.
uint32_t view_face_tag(int32_t x, int32_t y, int32_t face);
// Where the tag sits on a face (0..1 across, 0..1 down from the wall's top).
constexpr double kViewTagLeft = 0.2;
constexpr double kViewTagRight = 0.8;
constexpr double kViewTagTop = 0.25;
constexpr double kViewTagBottom = 0.75;

// What the ray of one column meets: the wall's perpendicular distance, whether it crossed an
// x edge (an east/west face), which side of the block it hit (a Heading), where along the face
// (0..1 from the left as the viewer sees it) and which block; and the goal box's distance when it
// is in front of that wall (else 0).
struct ViewRay {
  double wall_distance = 0;
  bool east_west_face = false;
  int32_t face = kHeadingNorth;
  double face_position = 0;
  int32_t block_x = 0;
  int32_t block_y = 0;
  double goal_distance = 0;
};
ViewRay cast_view_ray(const NavMap& map, int32_t x, int32_t y, int32_t heading, int column);

// Renders the view from cell (x, y) facing `heading` into frame (kFrameBytes, row-major), with the
// wall tags or, `wall_tags` false, plain walls (to measure what the tags are for).
void render_first_person_view(const NavMap& map, int32_t x, int32_t y, int32_t heading,
                              bool wall_tags, uint8_t* frame);
inline void render_first_person_view(const NavMap& map, int32_t x, int32_t y, int32_t heading,
                                     uint8_t* frame) {
  render_first_person_view(map, x, y, heading, true, frame);
}

}  // namespace rls
