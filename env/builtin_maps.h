// The built-in maps, by name, for --map NAME: the maze of the library's example, and generated
// perfect mazes (env/maze_generator.h) kept here as text so that a name always means the same
// map, whatever later changes the generator sees.
#pragma once

#include <cstddef>

namespace rls {

struct BuiltinMap {
  const char* name;
  const char* description;  // for --help
  const char* text;         // map text (env/nav_map.h)
};

// Every built-in map, in the order --help lists them; *count gets how many.
const BuiltinMap* builtin_maps(size_t* count);
// The map called `name`, or null.
const BuiltinMap* find_builtin_map(const char* name);

}  // namespace rls
