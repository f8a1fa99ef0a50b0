// The whole training step (Agent::gradient_step on a replay of distinct random frames, shaping off
// and on) and one-frame inference, one and two threads, plus a breakdown of the step into its
// parts and a check that two threads give bit-identical weights.
#pragma once

#include <cstdint>

#include "runtime/parallel.h"
#include "tools/bench/bench_util.h"

namespace rls::tools::bench {

struct StepOptions {
  int replay_frames = 1024;   // distinct random frames (and transitions) in the replay
  int determinism_steps = 3;  // steps compared between 1 and 2 threads; 0 skips the check
  int history = 1;            // frames per state (--history K)
};

struct StepBreakdown {               // ms per call, one thread count
  double target_forward = kMissing;  // Q'(s'), batch 32
  double online_forward = kMissing;  // Q(s)
  double backward = kMissing;        // Q backward
  double optimiser = kMissing;       // centred RMSProp over 1.68 M parameters
};

struct StepResults {
  double step_ms[2] = {kMissing, kMissing};          // shaping off; [threads - 1]
  double step_shaping_ms[2] = {kMissing, kMissing};  // shaping on (potentials cached)
  double step_cpu_ms = kMissing;  // one thread, CPU time (see Timing::cpu_median_ms)
  double step_shaping_cpu_ms = kMissing;
  // Shaping off, one thread, on the AVX2+FMA path beside the active one (see avx2_side_by_side).
  double step_avx2_ms = kMissing;
  double step_avx2_cpu_ms = kMissing;
  StepBreakdown breakdown[2];
  int determinism_steps = 0;
  // After determinism_steps steps from the same seed: Q and Q' parameters' CRC32, per thread count.
  uint32_t weights_crc[2][2] = {{0, 0}, {0, 0}};  // [shaping][threads - 1]
  bool deterministic = false;                     // every pair equal (only when checked)
  bool checked = false;
};

struct InferenceResults {
  double ms[2] = {kMissing, kMissing};
  double cpu_ms = kMissing;  // one thread, CPU time
  bool threads_identical = false;
  // models::InferenceNetwork from an rlsw file, the path firmware runs (one thread, direct
  // kernels, no scratch): [0] f32 file, [1] int8 file. Wall and CPU time.
  double file_ms[2] = {kMissing, kMissing};
  double file_cpu_ms[2] = {kMissing, kMissing};
};

bool run_step_cases(const TimingOptions& options, const StepOptions& step_options,
                    ParallelRunner* pool, StepResults* results);
bool run_inference_cases(const TimingOptions& options, int history, ParallelRunner* pool,
                         InferenceResults* results);

}  // namespace rls::tools::bench
