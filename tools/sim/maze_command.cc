// rlshape-sim maze: writes a generated perfect maze (env/maze_generator.h) as a map file that
// --map reads, so a user can start from one and edit it by hand.
#include <cstdint>
#include <cstdio>
#include <string>

#include "env/maze_generator.h"
#include "env/nav_map.h"
#include "tools/common/files.h"
#include "tools/common/flags.h"
#include "tools/sim/commands.h"

namespace rls::tools::sim {

int maze_main(int argc, char** argv) {
  constexpr const char* kCommand = "rlshape-sim maze";
  Flags flags(kCommand,
              {
                  {"size", "WxH",
                   "cells across and up (1..31 each; the map is 2W+1 x 2H+1 characters with "
                   "walls between the cells; default 3x3)"},
                  {"seed", "S", "random seed (default 1): the same seed gives the same maze"},
                  {"out", "FILE", "the map file to write (required; an existing file is kept)"},
              });
  if (!flags.parse(argc, argv)) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, "rlshape-sim maze [--size WxH] [--seed S] --out FILE",
                     "Writes a perfect maze (a random spanning tree of W x H cells, carved by a "
                     "depth-first search) as a map file: start bottom left facing up, goal top "
                     "right.");
    return 0;
  }
  MazeGeneratorConfig config;
  const std::string size = flags.text("size", "3x3");
  const size_t x = size.find('x');
  const auto all_digits = [](const std::string& text) {
    return !text.empty() && text.size() <= 4 &&
           text.find_first_not_of("0123456789") == std::string::npos;
  };
  if (x == std::string::npos || !all_digits(size.substr(0, x)) || !all_digits(size.substr(x + 1))) {
    flags.error("size", "'" + size + "' is not WxH (e.g. 5x5)");
    return 2;
  }
  config.cells_x = std::stoi(size.substr(0, x));
  config.cells_y = std::stoi(size.substr(x + 1));
  int64_t seed = 0;
  if (!flags.integer("seed", 0, INT64_MAX, 1, &seed)) return 2;
  config.seed = static_cast<uint64_t>(seed);
  if (!flags.has("out") || flags.text("out", "").empty()) {
    std::fprintf(stderr, "%s: --out FILE is required\n", kCommand);
    return 2;
  }
  const std::string out = flags.text("out", "");
  if (path_exists(out)) {
    std::fprintf(stderr, "%s: --out %s already exists; not replacing it\n", kCommand, out.c_str());
    return 2;
  }
  NavMap map;
  Status status = generate_perfect_maze(config, &map);
  if (!status.ok()) {
    flags.error("size", status.message());
    return 2;
  }
  char text[(NavMap::kMaxSide + 1) * NavMap::kMaxSide + 1];
  size_t length = 0;
  status = write_nav_map(map, text, sizeof text, &length);
  if (status.ok()) status = write_file_atomically(out, text, length);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message());
    return 1;
  }
  std::printf(
      "%s: %s: a %dx%d-cell perfect maze (seed %llu), a %dx%d map; shortest route %d "
      "moves\n",
      kCommand, out.c_str(), config.cells_x, config.cells_y,
      static_cast<unsigned long long>(config.seed), map.width, map.height,
      nav_map_floor_distance(map));
  return 0;
}

}  // namespace rls::tools::sim
