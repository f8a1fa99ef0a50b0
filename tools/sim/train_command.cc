// placeholder: implemented in a following commit
#include <cstdio>
#include "tools/sim/commands.h"
namespace rls::sim {
int train_main(int, char**) {
  std::fprintf(stderr, "rlshape-sim train: not built yet\n");
  return 1;
}
}  // namespace rls::sim
