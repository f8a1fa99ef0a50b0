// The first-person task in one RGB picture: on the left the map seen from above (walls dark,
// floor light, the start green, the goal red, the teacher's route from the start in blue), on the
// right every view the agent can see, laid out like the map: each floor cell holds its four views,
// clockwise from the top left facing north, east, south and west. The views the teacher sees on
// its route are framed in blue, the start's in green, the goal cell's in red. For people; the
// agent never sees it.
#pragma once

#include <cstdint>
#include <vector>

#include "env/first_person_maze.h"
#include "env/first_person_teacher.h"
#include "runtime/status.h"

namespace rls::tools {

struct SheetImage {
  std::vector<uint8_t> rgb;
  int width = 0;
  int height = 0;
};

// kOutOfRange when the picture would exceed kMaxSheetPixels (grid_sheet.h); `teacher` must be
// bound to `maze`.
Status render_first_person_sheet(const FirstPersonMaze& maze, const FirstPersonTeacher& teacher,
                                 SheetImage* out);

// How far one frame tells the task's states apart: of `states` (cell, heading) states, how many
// distinct views they show, how many states share their view with another, and how many of
// those share it with a state where the teacher acts otherwise (no policy of one frame can act
// right in both).
struct ViewAliasing {
  int32_t states = 0;
  int32_t distinct = 0;
  int32_t shared = 0;
  int32_t conflicting = 0;
};
// `teacher` must be bound to `maze`.
Status measure_view_aliasing(const FirstPersonMaze& maze, const FirstPersonTeacher& teacher,
                             ViewAliasing* out);

}  // namespace rls::tools
