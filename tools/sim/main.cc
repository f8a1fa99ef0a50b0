#include <cstdio>
#include <cstring>

#include "tools/sim/commands.h"

namespace {

struct Command {
  const char* name;
  int (*main)(int, char**);
  const char* summary;
};

const Command kCommands[] = {
    {"demo", rls::tools::sim::demo_main,
     "the 5x5 demo: shaping vs plain DQN, plot, sheet and weights"},
    {"train", rls::tools::sim::train_main,
     "train a DQN agent or, with --algo a2c|a3c, an actor-critic (with or without shaping) on a "
     "task"},
    {"record", rls::tools::sim::record_main,
     "write the teacher's demonstrations as NumPy files (frames, actions, episode starts)"},
    {"plan", rls::tools::sim::plan_main,
     "print the memory plan of a training run without running it"},
    {"experiment", rls::tools::sim::experiment_main,
     "run every curve of a paper figure over seeds, then the CSV and the SVG plot"},
    {"eval", rls::tools::sim::eval_main,
     "greedy test sessions with exported weights (f32 or int8)"},
    {"render", rls::tools::sim::render_main,
     "write a state's 84x84 image, or a sheet of every state (grid, first-person)"},
    {"maze", rls::tools::sim::maze_main, "write a generated perfect maze as a map file for --map"},
    {"aliasing", rls::tools::sim::aliasing_main,
     "how far a history of K frames tells the task's states apart (plain walls)"},
    {"serve", rls::tools::sim::serve_main,
     "serve a built-in task over the external-simulator protocol on stdin and stdout"},
};

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: rlshape-sim <command> [options]   (rlshape-sim <command> --help)\n\n");
  for (const Command& command : kCommands) {
    std::fprintf(out, "  %-10s %s\n", command.name, command.summary);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    print_usage(stdout);
    return 0;
  }
  for (const Command& command : kCommands) {
    if (std::strcmp(argv[1], command.name) == 0) return command.main(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "rlshape-sim: unknown command '%s'\n", argv[1]);
  print_usage(stderr);
  return 2;
}
