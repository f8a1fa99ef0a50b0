// int8 export calibrated on a grid task: the calibration frames are observations of the grid's
// states, the inputs the exported network will be asked about there. Host code.
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/status.h"
#include "tools/common/int8_calibration.h"

namespace rls::exporter {

// Most states rendered when the caller asks for all of them (a 30x30 grid has 900).
constexpr int64_t kMaxCalibrationStates = 1024;

// Renders `wanted` evenly spaced cells of the paper's `grid` x `grid` task (0: every cell, at most
// kMaxCalibrationStates) into frames, kFrameBytes each; *count says how many.
Status render_grid_states(int grid, int64_t wanted, std::vector<uint8_t>* frames, int* count);

// The whole int8 export: renders the states as above, calibrates (int8_calibration.h) and builds
// the rlsw file into *out; *report and *states say what calibration measured on how many states.
Status build_rlsw_calibrated_on_grid(const float* parameters, int actions, int grid, int64_t wanted,
                                     std::vector<uint8_t>* out, CalibrationReport* report,
                                     int* states);

}  // namespace rls::exporter
