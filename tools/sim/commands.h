// The subcommands of rlshape-sim; main.cc dispatches on argv[1]. Each returns the process exit code
// (0 success, 1 runtime failure, 2 bad usage) and gets argv without the program name.
#pragma once

namespace rls::tools::sim {

int render_main(int argc, char** argv);
int train_main(int argc, char** argv);
int plan_main(int argc, char** argv);
int experiment_main(int argc, char** argv);
int eval_main(int argc, char** argv);
int demo_main(int argc, char** argv);
int record_main(int argc, char** argv);
int maze_main(int argc, char** argv);
int aliasing_main(int argc, char** argv);
int serve_main(int argc, char** argv);

}  // namespace rls::tools::sim
