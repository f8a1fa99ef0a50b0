#include "env/nav_map.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <set>
#include <string>
#include <vector>

#include "env/builtin_maps.h"
#include "env/maze_generator.h"
#include "runtime/rng.h"
#include "tests/env/nav_test_maps.h"

namespace rls {
namespace {

Status parse(const std::string& text, NavMap* map, MapTextPlace* place = nullptr) {
  return parse_nav_map(text.data(), text.size(), map, place);
}

// A 4 x 3 map written by hand:      y
//   "#..G"   line 1 (top row)       2
//   ".#.."   line 2                 1
//   ">..#"   line 3 (bottom row)    0
// so the start is (0,0) facing east, the goal (3,2), the walls (0,2), (1,1), (3,0), which are
// cell indices x * 3 + y = 2, 4, 9; the only route is (0,0) (1,0) (2,0) (2,1) (3,1) (3,2): 5 moves.
void expect_hand_map(const NavMap& map) {
  EXPECT_EQ(map.width, 4);
  EXPECT_EQ(map.height, 3);
  EXPECT_EQ(map.start_x, 0);
  EXPECT_EQ(map.start_y, 0);
  EXPECT_EQ(map.start_heading, kHeadingEast);
  EXPECT_EQ(map.goal_x, 3);
  EXPECT_EQ(map.goal_y, 2);
  for (int32_t i = 0; i < NavMap::kMaxCells; ++i) {
    const bool wall = i == 2 || i == 4 || i == 9;
    EXPECT_EQ(map.walls[i], wall ? 1 : 0) << "cell index " << i;
  }
  EXPECT_EQ(map.free_cell_count(), 9);
  EXPECT_EQ(nav_map_floor_distance(map), 5);
}

TEST(NavMapParse, ReadsAHandMadeMapWithTheTopRowAsTheHighestY) {
  NavMap map;
  MapTextPlace place{7, 7};
  const Status status = parse("#..G\n.#..\n>..#\n", &map, &place);
  ASSERT_TRUE(status.ok()) << status.message();
  expect_hand_map(map);
  EXPECT_EQ(place.line, 0);  // cleared on success
  EXPECT_EQ(place.column, 0);
  EXPECT_TRUE(map.blocked(-1, 0));
  EXPECT_TRUE(map.blocked(4, 0));
  EXPECT_TRUE(map.blocked(0, 3));
}

TEST(NavMapParse, AcceptsCrLfNoFinalLineEndAndTrailingBlankLines) {
  const char* texts[] = {"#..G\r\n.#..\r\n>..#\r\n",
                         "#..G\n.#..\n>..#",
                         "#..G\r\n.#..\r\n>..#",
                         "#..G\n.#..\n>..#\n\n\n",
                         "#..G\r\n.#..\r\n>..#\r\n\r\n\r\n",
                         "#..G\n.#..\r\n>..#\n\r\n"};
  for (const char* text : texts) {
    NavMap map;
    const Status status = parse(text, &map);
    ASSERT_TRUE(status.ok()) << status.message() << " for " << text;
    expect_hand_map(map);
  }
}

TEST(NavMapParse, ReadsEachStartCharacterAsItsHeading) {
  const struct {
    char c;
    int32_t heading;
  } cases[] = {{'S', kHeadingNorth},
               {'^', kHeadingNorth},
               {'>', kHeadingEast},
               {'v', kHeadingSouth},
               {'<', kHeadingWest}};
  for (const auto& c : cases) {
    NavMap map;
    const std::string text = std::string("..\n") + c.c + "G\n";
    ASSERT_TRUE(parse(text, &map).ok()) << c.c;
    EXPECT_EQ(map.start_heading, c.heading) << c.c;
    EXPECT_EQ(map.start_x, 0);
    EXPECT_EQ(map.start_y, 0);
    EXPECT_EQ(map.goal_x, 1);
    EXPECT_EQ(map.goal_y, 0);
  }
}

TEST(NavMapParse, AcceptsTheLargestMap) {
  // 64 x 64 of floor, the start at the bottom-left, the goal at the top-right: 63 + 63 moves.
  std::string text;
  for (int row = 0; row < 64; ++row) {
    std::string line(64, '.');
    if (row == 0) line[63] = 'G';
    if (row == 63) line[0] = 'S';
    text += line + "\n";
  }
  NavMap map;
  const Status status = parse(text, &map);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(map.width, 64);
  EXPECT_EQ(map.height, 64);
  EXPECT_EQ(map.goal_x, 63);
  EXPECT_EQ(map.goal_y, 63);
  EXPECT_EQ(nav_map_floor_distance(map), 126);
}

struct BadCase {
  const char* what;
  std::string text;
  int32_t line;  // the expected place; 0 when the error has none
  int32_t column;
  const char* message_part;
};

std::string rows(int32_t count, int32_t width) {
  std::string text;
  for (int32_t row = 0; row < count; ++row) {
    std::string line(static_cast<size_t>(width), '.');
    if (row == 0) line[0] = 'S';
    if (row == count - 1) line[static_cast<size_t>(width) - 1] = 'G';
    text += line + "\n";
  }
  return text;
}

TEST(NavMapParse, RefusesEveryBadInputAtItsPlace) {
  const BadCase cases[] = {
      {"no start", "..G\n...\n", 0, 0, "no start"},
      {"two starts", "S.G\n..^\n", 2, 3, "two starts"},
      {"no goal", "S..\n...\n", 0, 0, "no goal"},
      {"two goals", "S.G\nG..\n", 2, 1, "two goals"},
      // The goal's place, as the header says.
      {"goal unreachable", "S#G\n.#.\n", 1, 3, "cannot be reached"},
      // Line 2 is short: its first missing character is column 3. Long: the extra is column 4.
      {"ragged, short", "S.G\n..\n", 2, 3, "ragged"},
      {"ragged, long", "S.G\n....\n", 2, 4, "ragged"},
      {"character x", "S.x\n..G\n", 1, 3, "'x'"},
      {"a tab", "S\t.\n..G\n", 1, 2, "0x09"},
      {"a lone CR in a row", "S\r.\n..G\n", 1, 2, "0x0d"},
      {"a CR before CRLF", "S.G\r\r\n....\r\n", 1, 4, "0x0d"},
      {"one row", "S.G\n", 0, 0, "each side"},
      {"one column", "S\n.\nG\n", 0, 0, "each side"},
      {"65 columns", rows(2, 65), 1, 65, "columns"},
      {"65 rows", rows(65, 2), 65, 1, "rows"},
      {"empty", "", 0, 0, "empty"},
      {"only a line end", "\n", 0, 0, "empty"},
      {"an empty line between rows", "S.G\n\n...\n", 2, 1, "empty"},
      {"an empty line first", "\nS.G\n...\n", 1, 1, "empty"},
      {"an empty CRLF line between rows", "S.\r\n\r\n.G\r\n", 2, 1, "empty"},
  };
  for (const BadCase& c : cases) {
    NavMap map;
    map.width = 99;  // must survive a failed parse
    MapTextPlace place{-5, -5};
    const Status status = parse(c.text, &map, &place);
    EXPECT_FALSE(status.ok()) << c.what;
    EXPECT_NE(std::strstr(status.message(), c.message_part), nullptr)
        << c.what << ": " << status.message();
    EXPECT_EQ(place.line, c.line) << c.what << ": " << status.message();
    EXPECT_EQ(place.column, c.column) << c.what << ": " << status.message();
    EXPECT_EQ(map.width, 99) << c.what;
    // A null place is allowed.
    EXPECT_FALSE(parse(c.text, &map, nullptr).ok()) << c.what;
  }
}

TEST(NavMapParse, RefusesBinaryTextNamingTheByte) {
  // Byte 5 (0-based) of "S.G\n.\0.\n" is the NUL; byte 5 of "S.G\n.\xc3\xa9\n" is 0xc3.
  const std::string nul("S.G\n.\0.\n", 8);
  const std::string high("S.G\n.\xc3\xa9\n");
  const std::string del("S.G\n.\x7f.\n");  // 0x7f is 7-bit but not one of the characters
  NavMap map;
  Status status = parse(nul, &map);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(std::strstr(status.message(), "byte 5 is 0x00"), nullptr) << status.message();
  status = parse(high, &map);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(std::strstr(status.message(), "byte 5 is 0xc3"), nullptr) << status.message();
  MapTextPlace place;
  status = parse(del, &map, &place);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(place.line, 2);
  EXPECT_EQ(place.column, 2);
}

TEST(NavMapParse, RefusesALoneCarriageReturnAfterTheLastRow) {
  // '\r' is only part of a "\r\n" line end; alone it is a character outside the set, in the
  // trailing blank lines as much as in a row (nav_map.cc: "a '\r' anywhere else is a bad
  // character"). The first two are refused; the last two, where a blank line comes before the
  // lone '\r', must be too.
  const char* texts[] = {"S.G\n...\n\r", "S.G\n...\n\r\r\n", "S.G\n...\n\n\r",
                         "S.G\n...\n\n\r\r\n"};
  const char* shown[] = {"S.G\\n...\\n\\r", "S.G\\n...\\n\\r\\r\\n", "S.G\\n...\\n\\n\\r",
                         "S.G\\n...\\n\\n\\r\\r\\n"};
  for (size_t i = 0; i < 4; ++i) {
    NavMap map;
    EXPECT_FALSE(parse(texts[i], &map).ok()) << "accepted \"" << shown[i] << "\"";
  }
}

TEST(NavMapParse, FormatsErrorsWithTheNameAndPlace) {
  NavMap map;
  MapTextPlace place;
  const Status status = parse("S.x\n..G\n", &map, &place);
  char text[256];
  format_map_error("m.txt", place, status, text, sizeof text);
  EXPECT_EQ(std::string(text), std::string("m.txt:1:3: ") + status.message());
  format_map_error("m.txt", MapTextPlace{}, status, text, sizeof text);
  EXPECT_EQ(std::string(text), std::string("m.txt: ") + status.message());
  char small[6];
  format_map_error("m.txt", place, status, small, sizeof small);
  EXPECT_STREQ(small, "m.txt");  // truncated to capacity, NUL included
}

TEST(NavMapWrite, RoundTripsRandomMapsThroughTheParser) {
  Rng rng(11, 3);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const NavMap map = test_maps::random_nav_map(rng, 2, trial < 20 ? 64 : 16, 30);
    if (test_maps::reference_floor_distance(map) < 0) continue;  // the parser would refuse it
    const size_t needed = static_cast<size_t>(map.width + 1) * map.height + 1;
    std::vector<char> text(needed + 8, 'z');
    size_t length = 0;
    EXPECT_EQ(write_nav_map(map, text.data(), needed - 1, &length).code(),
              StatusCode::kOutOfMemory);
    ASSERT_TRUE(write_nav_map(map, text.data(), needed, &length).ok());
    ASSERT_EQ(length, needed - 1);
    EXPECT_EQ(text[length], '\0');
    EXPECT_EQ(text[length - 1], '\n');
    NavMap back;
    const Status status = parse_nav_map(text.data(), length, &back, nullptr);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(back.width, map.width);
    EXPECT_EQ(back.height, map.height);
    EXPECT_EQ(back.start_x, map.start_x);
    EXPECT_EQ(back.start_y, map.start_y);
    EXPECT_EQ(back.start_heading, map.start_heading);
    EXPECT_EQ(back.goal_x, map.goal_x);
    EXPECT_EQ(back.goal_y, map.goal_y);
    EXPECT_EQ(std::memcmp(back.walls, map.walls, sizeof map.walls), 0);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(NavMapFloorDistance, MatchesAQueueBfsOnRandomMaps) {
  Rng rng(5, 9);
  int unreachable = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const NavMap map = test_maps::random_nav_map(rng, 2, trial < 50 ? 64 : 20, trial % 50);
    const int32_t expected = test_maps::reference_floor_distance(map);
    EXPECT_EQ(nav_map_floor_distance(map), expected) << "trial " << trial;
    unreachable += expected < 0 ? 1 : 0;
  }
  EXPECT_GT(unreachable, 10);  // both outcomes were exercised
  EXPECT_LT(unreachable, 490);
}

// A perfect maze of cells_x x cells_y lattice cells: lattice cells at odd (x, y), every one of
// them floor; the other floor cells are openings between two lattice cells adjacent along x or y;
// the border and the even-even cells are walls; and the floor graph is a tree (connected, and
// openings = lattice cells - 1). Start (1,1) facing north, goal the top-right lattice cell.
void expect_perfect_maze(const NavMap& map, int32_t cells_x, int32_t cells_y) {
  ASSERT_EQ(map.width, 2 * cells_x + 1);
  ASSERT_EQ(map.height, 2 * cells_y + 1);
  int32_t openings = 0;
  int32_t floor = 0;
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y) {
      const bool wall = test_maps::is_wall(map, x, y);
      floor += wall ? 0 : 1;
      const bool border = x == 0 || y == 0 || x == map.width - 1 || y == map.height - 1;
      if (x % 2 == 1 && y % 2 == 1) {
        EXPECT_FALSE(wall) << "lattice cell " << x << "," << y;
      } else if (border || (x % 2 == 0 && y % 2 == 0)) {
        EXPECT_TRUE(wall) << x << "," << y;
      } else {
        openings += wall ? 0 : 1;  // between (x-1,y),(x+1,y) or (x,y-1),(x,y+1), both lattice
      }
    }
  }
  EXPECT_EQ(openings, cells_x * cells_y - 1);
  const auto distance = test_maps::cell_distances(map, 1, 1);
  int32_t reached = 0;
  for (int32_t x = 0; x < map.width; ++x) {
    for (int32_t y = 0; y < map.height; ++y)
      reached += distance[x][y] >= 0 ? 1 : 0;
  }
  EXPECT_EQ(reached, floor);  // connected
  EXPECT_EQ(map.start_x, 1);
  EXPECT_EQ(map.start_y, 1);
  EXPECT_EQ(map.start_heading, kHeadingNorth);
  EXPECT_EQ(map.goal_x, 2 * cells_x - 1);
  EXPECT_EQ(map.goal_y, 2 * cells_y - 1);
}

TEST(MazeGenerator, MakesPerfectMazesOfEverySize) {
  Rng rng(3, 4);
  std::vector<std::pair<int32_t, int32_t>> sizes = {{1, 2}, {2, 1}, {1, 31}, {31, 1}, {31, 31},
                                                    {2, 2}, {3, 3}, {5, 5},  {7, 7}};
  for (int i = 0; i < 60; ++i) {
    sizes.emplace_back(1 + static_cast<int32_t>(rng.uniform_below(31)),
                       2 + static_cast<int32_t>(rng.uniform_below(30)));
  }
  uint64_t seed = 100;
  for (const auto& [cx, cy] : sizes) {
    NavMap map;
    const Status status = generate_perfect_maze(MazeGeneratorConfig{cx, cy, seed++}, &map);
    ASSERT_TRUE(status.ok()) << cx << "x" << cy << ": " << status.message();
    SCOPED_TRACE(testing::Message() << cx << "x" << cy);
    expect_perfect_maze(map, cx, cy);
  }
}

TEST(MazeGenerator, IsDeterministicPerSeedAndDiffersAcrossSeeds) {
  std::set<std::string> distinct;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    NavMap a;
    NavMap b;
    ASSERT_TRUE(generate_perfect_maze(MazeGeneratorConfig{6, 5, seed}, &a).ok());
    ASSERT_TRUE(generate_perfect_maze(MazeGeneratorConfig{6, 5, seed}, &b).ok());
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "seed " << seed;
    distinct.insert(std::string(reinterpret_cast<const char*>(a.walls), a.cell_count()));
  }
  EXPECT_GT(distinct.size(), 1u);
}

TEST(MazeGenerator, RejectsSizesOutOfRange) {
  const int32_t bad[][2] = {{0, 3}, {3, 0}, {-1, 3}, {32, 3}, {3, 32}, {1, 1}, {100, 100}};
  for (const auto& size : bad) {
    NavMap map;
    map.width = 42;
    const Status status = generate_perfect_maze(MazeGeneratorConfig{size[0], size[1], 1}, &map);
    EXPECT_EQ(status.code(), StatusCode::kOutOfRange) << size[0] << "x" << size[1];
    EXPECT_EQ(map.width, 42);
  }
  EXPECT_FALSE(generate_perfect_maze(MazeGeneratorConfig{}, nullptr).ok());
}

// The number before `word` in a built-in map's description ("routes of 12 moves"), or -1.
int32_t number_before(const char* text, const char* word) {
  const char* at = std::strstr(text, word);
  if (at == nullptr) return -1;
  const char* p = at - 1;
  while (p > text && *p == ' ')
    --p;
  while (p > text && p[-1] >= '0' && p[-1] <= '9')
    --p;
  return std::atoi(p);
}

TEST(BuiltinMaps, EveryMapParsesAndIsFoundByName) {
  size_t count = 0;
  const BuiltinMap* maps = builtin_maps(&count);
  ASSERT_GE(count, 4u);
  std::set<std::string> names;
  for (size_t i = 0; i < count; ++i) {
    NavMap map;
    MapTextPlace place;
    const Status status = parse_nav_map(maps[i].text, std::strlen(maps[i].text), &map, &place);
    EXPECT_TRUE(status.ok()) << maps[i].name << ":" << place.line << ":" << place.column << ": "
                             << status.message();
    EXPECT_EQ(find_builtin_map(maps[i].name), &maps[i]);
    EXPECT_TRUE(names.insert(maps[i].name).second) << "duplicate " << maps[i].name;
    EXPECT_GT(std::strlen(maps[i].description), 0u);
    // The top-down route the description states is the queue BFS's.
    const int32_t moves = number_before(maps[i].description, "move");
    if (moves > 0) {
      EXPECT_EQ(test_maps::reference_floor_distance(map), moves) << maps[i].name;
    }
  }
  EXPECT_EQ(find_builtin_map("no such map"), nullptr);
  EXPECT_EQ(find_builtin_map(nullptr), nullptr);
  // Counted by hand in rooms3 (builtin_maps.cc): up 2, right 2, down 2, right 2, up 4.
  NavMap rooms3;
  const char* text = find_builtin_map("rooms3")->text;
  ASSERT_TRUE(parse_nav_map(text, std::strlen(text), &rooms3, nullptr).ok());
  EXPECT_EQ(nav_map_floor_distance(rooms3), 12);
}

TEST(BuiltinMaps, TheRoomsMapsAreTheGeneratedMazesTheyNameAndArePerfect) {
  // Descriptions say "a WxW-cell perfect maze (generated, seed N ...".
  size_t count = 0;
  const BuiltinMap* maps = builtin_maps(&count);
  int checked = 0;
  for (size_t i = 0; i < count; ++i) {
    if (std::strncmp(maps[i].name, "rooms", 5) != 0) continue;
    const int32_t cells = std::atoi(maps[i].name + 5);
    const char* seed_text = std::strstr(maps[i].description, "seed ");
    ASSERT_NE(seed_text, nullptr) << maps[i].name;
    const int32_t seed = std::atoi(seed_text + 5);
    NavMap parsed;
    ASSERT_TRUE(parse_nav_map(maps[i].text, std::strlen(maps[i].text), &parsed, nullptr).ok());
    SCOPED_TRACE(maps[i].name);
    expect_perfect_maze(parsed, cells, cells);
    NavMap generated;
    ASSERT_TRUE(generate_perfect_maze(
                    MazeGeneratorConfig{cells, cells, static_cast<uint64_t>(seed)}, &generated)
                    .ok());
    char text[NavMap::kMaxCells + NavMap::kMaxSide + 1];
    size_t length = 0;
    ASSERT_TRUE(write_nav_map(generated, text, sizeof text, &length).ok());
    EXPECT_EQ(std::string(text, length), std::string(maps[i].text)) << "seed " << seed;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

}  // namespace
}  // namespace rls
