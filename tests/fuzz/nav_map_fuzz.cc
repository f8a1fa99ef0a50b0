// libFuzzer target for the map parser: the input is map text. What parse_nav_map accepts must be
// a map of the allowed size whose start and goal are distinct floor cells inside it, the start's
// heading one of four, the goal reachable; written back by write_nav_map and parsed again it
// must be the same map, and its text the same text again. What it refuses must leave the output
// untouched and name a place inside the text.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "env/nav_map.h"

namespace {

void require(bool condition) {
  if (!condition) __builtin_trap();
}

bool same_map(const rls::NavMap& a, const rls::NavMap& b) {
  return a.width == b.width && a.height == b.height && a.start_x == b.start_x &&
         a.start_y == b.start_y && a.start_heading == b.start_heading && a.goal_x == b.goal_x &&
         a.goal_y == b.goal_y &&
         std::memcmp(a.walls, b.walls, static_cast<size_t>(a.cell_count())) == 0;
}

void check_map(const rls::NavMap& map) {
  require(map.width >= rls::NavMap::kMinSide && map.width <= rls::NavMap::kMaxSide);
  require(map.height >= rls::NavMap::kMinSide && map.height <= rls::NavMap::kMaxSide);
  require(map.inside(map.start_x, map.start_y) && map.inside(map.goal_x, map.goal_y));
  require(!map.blocked(map.start_x, map.start_y) && !map.blocked(map.goal_x, map.goal_y));
  require(map.start_x != map.goal_x || map.start_y != map.goal_y);
  require(map.start_heading >= 0 && map.start_heading < rls::kHeadingCount);
  for (int32_t i = 0; i < map.cell_count(); ++i)
    require(map.walls[i] <= 1);
  for (int32_t i = map.cell_count(); i < rls::NavMap::kMaxCells; ++i)
    require(map.walls[i] == 0);
  const int32_t distance = rls::nav_map_floor_distance(map);
  require(distance >= 1 && distance < map.free_cell_count());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  rls::NavMap* map = new rls::NavMap();
  map->width = -7;  // a marker: a refused text must not touch the output
  rls::MapTextPlace place;
  const rls::Status status = rls::parse_nav_map(text, size, map, &place);
  if (!status.ok()) {
    require(map->width == -7);
    require(place.line >= 0 && place.column >= 0);
    if (place.line > 0) {
      size_t lines = 1;
      for (size_t i = 0; i < size; ++i)
        lines += data[i] == '\n' ? 1 : 0;
      require(static_cast<size_t>(place.line) <= lines && place.column >= 1);
    }
    char line[rls::Status::kMessageCapacity + 64];
    rls::format_map_error("fuzz.map", place, status, line, sizeof(line));
    require(std::strncmp(line, "fuzz.map:", 9) == 0);
    delete map;
    return 0;
  }
  check_map(*map);

  std::vector<char> written((map->width + 1) * map->height + 1);
  size_t length = 0;
  require(!rls::write_nav_map(*map, written.data(), written.size() - 1, &length).ok());
  require(rls::write_nav_map(*map, written.data(), written.size(), &length).ok());
  require(length + 1 == written.size() && written[length] == '\0');
  rls::NavMap* again = new rls::NavMap();
  require(rls::parse_nav_map(written.data(), length, again, nullptr).ok());
  require(same_map(*map, *again));
  std::vector<char> rewritten(written.size());
  size_t length_again = 0;
  require(rls::write_nav_map(*again, rewritten.data(), rewritten.size(), &length_again).ok());
  require(length_again == length && std::memcmp(written.data(), rewritten.data(), length) == 0);
  delete again;
  delete map;
  return 0;
}
