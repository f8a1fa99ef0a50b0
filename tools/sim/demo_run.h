// A training run's recorded demonstrations (--demos): the folder read whole and held to what the
// run recorded before its folder is touched, and the args lines that record the set (folder,
// pairs, CRC32s) so that --resume and every reader of the run find the same one.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "runtime/host/demo_folder.h"
#include "tools/common/flags.h"
#include "tools/common/run_options.h"

namespace rls::tools::sim {

// Checks options.demos whole (check_demo_folder) and against the pairs and CRC32s the run
// recorded (a resumed run's args, or --demos-pairs and --demos-crc32 given); then sets options'
// folder (absolute) and CRC32s from the files. False after a one-line error on stderr.
bool check_run_demos(const char* command, const Flags& flags, RunOptions& options,
                     DemoFolder* demos);

// The flags a run's args record for its set: demos, demos-pairs, demos-crc32.
std::vector<std::pair<std::string, std::string>> demo_arguments(const DemoFolder& demos);

}  // namespace rls::tools::sim
