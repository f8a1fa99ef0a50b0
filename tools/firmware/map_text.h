// The firmware's map for the first-person task: a NavMap made from map text (env/nav_map.h's
// format) when the image is compiled, so it sits in flash and costs no RAM. The firmware reads no
// files and cannot run env/'s parser (parse_nav_map's reachability search keeps 24 KB of queue and
// distances on the stack, three times the firmware's whole stack), so the host checks the text
// (rlshape-firmware-table loads it with tools/common/task.cc's load_map, which parses it, and
// writes it into the table) and this only reads the cells: '#' wall, every other character
// floor; 'G' the goal, 'S' '^' '>' 'v' '<' the start. What the firmware then renders is checked
// frame by frame against the host's CRCs, so a misread map cannot pass.
#pragma once

#include <cstdint>

#include "env/nav_map.h"

namespace rls::firmware {

constexpr NavMap nav_map_from_text(const char* text) {
  NavMap map{};
  // The rows (blank lines after the last are none) and the width, the first row's length.
  int32_t rows = 0;
  int32_t width = 0;
  int32_t column = 0;
  for (const char* p = text;; ++p) {
    if (*p == '\r') continue;
    if (*p == '\n' || *p == '\0') {
      if (column > 0) {
        if (rows == 0) width = column;
        ++rows;
      }
      column = 0;
      if (*p == '\0') break;
      continue;
    }
    ++column;
  }
  map.width = width;
  map.height = rows;
  int32_t row = 0;
  column = 0;
  for (const char* p = text; *p != '\0'; ++p) {
    const char c = *p;
    if (c == '\r') continue;
    if (c == '\n') {
      if (column > 0) ++row;
      column = 0;
      continue;
    }
    // The top row of the text is y = height - 1.
    const int32_t x = column++;
    const int32_t y = rows - 1 - row;
    if (x >= width || y < 0 || x >= NavMap::kMaxSide || y >= NavMap::kMaxSide) continue;
    map.walls[x * rows + y] = c == '#' ? 1 : 0;
    if (c == 'G') {
      map.goal_x = x;
      map.goal_y = y;
    }
    int32_t heading = -1;
    if (c == 'S' || c == '^') heading = kHeadingNorth;
    if (c == '>') heading = kHeadingEast;
    if (c == 'v') heading = kHeadingSouth;
    if (c == '<') heading = kHeadingWest;
    if (heading >= 0) {
      map.start_x = x;
      map.start_y = y;
      map.start_heading = heading;
    }
  }
  return map;
}

}  // namespace rls::firmware
