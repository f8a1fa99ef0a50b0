// scores.csv of the actor-critics (--algo a2c and a3c share its columns): opened with its header
// (or for appending, on --resume) and one synced row an epoch (train_a2c.cc).
#pragma once

#include "models/a2c_protocol.h"
#include "runtime/host/posix_file.h"
#include "tools/sim/train_steps.h"

namespace rls::tools::sim::train {

int open_a2c_scores(const CommandLine& line, AppendFileWriter* scores);
int write_row(const CommandLine& line, AppendFileWriter& scores, const models::A2cEpochResult& r,
              double seconds);

}  // namespace rls::tools::sim::train
