// NavMap: a floor plan for the navigation tasks beyond the paper's open grid (the top-down maze and
// the first-person maze): a rectangle of wall and floor cells with one start, its heading, and one
// goal. It is parsed once from text at startup into this fixed-size object, so the tasks built on
// it need no heap and no pointer back to the text.
//
// The text format, one row a line, the top row first (so the file reads like the top-down view):
//   '#' wall, '.' floor, 'G' the goal (floor), 'S' the start facing up the page, or '^' '>' 'v' '<'
//   the start facing up, right, down or left. Rows end in "\n" or "\r\n"; blank lines after the
//   last row are ignored. Every row has the same length; each side is kMinSide..kMaxSide; outside
//   the map is wall; the goal must be reachable from the start through floor cells (4-connected).
//
// Coordinates are the maze's: x is the column from the left, y the row from the bottom (the top
// row of the text is y = height - 1), so y + 1 is "up the page" and heading north.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls {

// Clockwise from up the page: turning right adds 1, turning left subtracts 1 (mod 4).
enum Heading : int32_t {
  kHeadingNorth = 0,  // y + 1
  kHeadingEast = 1,   // x + 1
  kHeadingSouth = 2,  // y - 1
  kHeadingWest = 3,   // x - 1
};
constexpr int32_t kHeadingCount = 4;

// The cell one step along `heading` from (x, y).
inline void step_along(int32_t heading, int32_t x, int32_t y, int32_t* next_x, int32_t* next_y) {
  *next_x = x + (heading == kHeadingEast ? 1 : heading == kHeadingWest ? -1 : 0);
  *next_y = y + (heading == kHeadingNorth ? 1 : heading == kHeadingSouth ? -1 : 0);
}

struct NavMap {
  static constexpr int32_t kMinSide = 2;
  static constexpr int32_t kMaxSide = 64;
  static constexpr int32_t kMaxCells = kMaxSide * kMaxSide;
  // The longest map text that can be valid: kMaxSide rows of kMaxSide characters and "\r\n",
  // plus room for trailing blank lines. Readers of map files refuse longer files unread.
  static constexpr size_t kMaxTextBytes = 64 * 1024;

  int32_t width = 0;
  int32_t height = 0;
  int32_t start_x = 0;
  int32_t start_y = 0;
  int32_t start_heading = kHeadingNorth;
  int32_t goal_x = 0;
  int32_t goal_y = 0;
  // 1 for a wall, by cell index x * height + y (the grid's numbering: cell number = index + 1).
  uint8_t walls[kMaxCells] = {};

  bool inside(int32_t x, int32_t y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  int32_t cell_index(int32_t x, int32_t y) const { return x * height + y; }
  int32_t cell_count() const { return width * height; }
  // Outside the map is wall.
  bool blocked(int32_t x, int32_t y) const { return !inside(x, y) || walls[cell_index(x, y)] != 0; }
  int32_t free_cell_count() const;
};

// Where in the text a parse error is: 1-based line and column, 0 when the error has no place
// (an empty text, an unreachable goal reports the goal's place).
struct MapTextPlace {
  int32_t line = 0;
  int32_t column = 0;
};

// Parses `bytes` of map text into *out (replaced only on success). On failure the Status says what
// is wrong ("character 'x' is not one of # . G S ^ > v <", "no goal (G)", "two starts: line 2,
// column 3 and line 5, column 1", "the goal cannot be reached from the start", ...) and *place,
// unless null, gets where; callers prefix the file's name and the place (format_map_error).
Status parse_nav_map(const char* text, size_t bytes, NavMap* out, MapTextPlace* place);

// "NAME:LINE:COLUMN: message" (or "NAME: message" without a place), truncated to `capacity`.
void format_map_error(const char* name, const MapTextPlace& place, const Status& status, char* text,
                      size_t capacity);

// Writes `map` as map text (rows top first, "\n" after each, the start as ^ > v <) into `text`
// (capacity bytes, NUL-terminated); *length gets the bytes written without the NUL. kOutOfMemory
// if it does not fit: (width + 1) * height + 1 bytes are needed.
Status write_nav_map(const NavMap& map, char* text, size_t capacity, size_t* length);

// The fewest moves from the start to the goal between 4-connected floor cells, by breadth-first
// search; -1 when the goal cannot be reached. Used by the parser; a lower bound for any task's
// route on the map.
int32_t nav_map_floor_distance(const NavMap& map);

}  // namespace rls
