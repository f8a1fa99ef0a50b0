// The train processes of one experiment, J at a time: each started with its log as stdout and
// stderr, a run another process is training waited for, and SIGINT or SIGTERM passed on to every
// running train so that each writes its checkpoint before the experiment ends.
#pragma once

#include <cstdint>
#include <vector>

#include "tools/sim/experiment_runs.h"

namespace rls::tools::sim {

// The run's directory already holds `epochs` summarised epochs.
bool run_finished(const ExperimentRun& run, int64_t epochs);

// Runs the pending runs J at a time. A run that another process is training (another
// experiment's, through a reused link) waits until that process ends, then is resumed here if it
// still lacks epochs. Returns the number of failed runs.
int run_pending(std::vector<ExperimentRun*> pending, int64_t epochs, int64_t jobs);

// SIGINT or SIGTERM arrived while run_pending ran (its runs then stopped at a checkpoint).
bool experiment_stop_requested();

}  // namespace rls::tools::sim
