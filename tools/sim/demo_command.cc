// placeholder until rlshape-sim demo lands
#include <cstdio>

#include "tools/sim/commands.h"

namespace rls::sim {

int demo_main(int, char**) {
  std::fprintf(stderr, "rlshape-sim demo: not built yet\n");
  return 1;
}

}  // namespace rls::sim
