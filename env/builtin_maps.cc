#include "env/builtin_maps.h"

#include <cstring>

namespace rls {
namespace {

const BuiltinMap kMaps[] = {
    {"example", "5x5: the library's example maze (a 9-move route)",
     "...G.\n"
     ".###.\n"
     "...#.\n"
     "##.#.\n"
     "S....\n"},
    {"rooms3",
     "7x7: a 3x3-cell perfect maze, the size of MiniWorld's MazeS3 (generated, seed 1; routes of "
     "12 moves top-down, 16 actions first-person)",
     "#######\n"
     "#....G#\n"
     "#####.#\n"
     "#...#.#\n"
     "#.#.#.#\n"
     "#^#...#\n"
     "#######\n"},
    {"rooms5",
     "11x11: a 5x5-cell perfect maze (generated, seed 2; routes of 24 moves top-down, 33 actions "
     "first-person)",
     "###########\n"
     "#........G#\n"
     "#.#####.###\n"
     "#...#.#...#\n"
     "###.#.###.#\n"
     "#.....#...#\n"
     "#####.#.#.#\n"
     "#...#.#.#.#\n"
     "#.#.###.#.#\n"
     "#^#.....#.#\n"
     "###########\n"},
    {"rooms7",
     "15x15: a 7x7-cell perfect maze (generated, seed 1; routes of 40 moves top-down, 53 actions "
     "first-person)",
     "###############\n"
     "#...#...#....G#\n"
     "###.#.#.#.#.###\n"
     "#...#.#...#...#\n"
     "#.###.#####.#.#\n"
     "#.....#...#.#.#\n"
     "#.#####.#.###.#\n"
     "#.#...#.#...#.#\n"
     "#.###.#.###.#.#\n"
     "#.....#.#.#...#\n"
     "#####.#.#.###.#\n"
     "#...#.#.#...#.#\n"
     "#.#.###.#.###.#\n"
     "#^#.....#.....#\n"
     "###############\n"},
};

}  // namespace

const BuiltinMap* builtin_maps(size_t* count) {
  *count = sizeof(kMaps) / sizeof(kMaps[0]);
  return kMaps;
}

const BuiltinMap* find_builtin_map(const char* name) {
  if (name == nullptr) return nullptr;
  for (const BuiltinMap& map : kMaps) {
    if (std::strcmp(map.name, name) == 0) return &map;
  }
  return nullptr;
}

}  // namespace rls
