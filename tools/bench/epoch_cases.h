// Whole epochs of the real training loop (models::run_epoch on a GridNav, replay, P trained,
// shaping on), set up as `rlshape-sim train` sets up a run: the same option parser and defaults,
// the pool before the plan, one exactly-planned region. The replay is warmed by real epochs
// first, so that the timed one is epoch 3 of a real run (its epsilon, replay and target-update
// rhythm); its state is saved as a checkpoint in memory, and every timed run (each repeat, and
// the 2-thread run) starts from that same state, so they do the same work.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

struct EpochOptions {
  int64_t steps = 2500;   // training steps per epoch (the paper's)
  int warmup_epochs = 2;  // real epochs before the timed one
  int repeats = 1;        // timed runs of the same epoch from the same state; the median is kept
  int p_epochs = 50;      // P's training epochs before the warm-up (train's default; not timed)
  int history = 1;        // frames per state (--history K)
};

struct EpochCase {
  std::string key;  // JSON key: "epoch_s_15x15_1t", ...
  int grid = 0;
  int threads = 1;
  bool low_epsilon = false;       // epsilon 0.1 throughout (else the default schedule from 1.0)
  double seconds = kMissing;      // wall, median of the repeats: run_epoch, test session included
  double cpu_seconds = kMissing;  // the calling thread's CPU time (1 thread only)
  float epsilon_start = 0, epsilon_end = 0;    // over the timed epoch
  int64_t grad_steps = 0, target_updates = 0;  // in the timed epoch
  bool test_success = false;
  uint32_t weights_crc = 0;  // Q and Q' after the timed epoch
  bool repeats_identical =
      true;  // every repeat ended with the same weights (a check of the restore)
};

struct EpochResults {
  EpochOptions options;
  std::vector<EpochCase> cases;  // 5x5 1t, 15x15 1t, 15x15 2t, 15x15 eps 0.1 1t
  // The 15x15 epoch at 2 threads ended with the same weights, counters and test as at 1 thread.
  bool threads_identical = false;
  bool checked = false;
};

// Runs every case; false (after printing why) on a failure. Uses its own thread pools and
// leaves the kernels' runner unset.
bool run_epoch_cases(const EpochOptions& options, EpochResults* results);

// A case by key, or null.
const EpochCase* find_epoch_case(const EpochResults& results, const std::string& key);

}  // namespace rls::tools::bench
