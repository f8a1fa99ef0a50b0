// The calibration frames of an int8 export: observations of a grid's states, the inputs the
// exported network will be asked about on that grid. Host code.
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/status.h"

namespace rls::exporter {

// Most states rendered when the caller asks for all of them (a 30x30 grid has 900).
constexpr int64_t kMaxCalibrationStates = 1024;

// Renders `wanted` evenly spaced cells of the paper's `grid` x `grid` task (0: every cell, at most
// kMaxCalibrationStates) into frames, kFrameBytes each; *count says how many.
Status render_grid_states(int grid, int64_t wanted, std::vector<uint8_t>* frames, int* count);

}  // namespace rls::exporter
