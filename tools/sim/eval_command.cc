// placeholder until rlshape-sim eval lands
#include <cstdio>

#include "tools/sim/commands.h"

namespace rls::sim {

int eval_main(int, char**) {
  std::fprintf(stderr, "rlshape-sim eval: not built yet\n");
  return 1;
}

}  // namespace rls::sim
