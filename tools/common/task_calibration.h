// int8 export calibrated on a task: the calibration frames are observations of the task's states,
// the inputs the exported network will be asked about there. Host code.
#pragma once

#include <cstdint>
#include <vector>

#include "models/export/int8_calibration.h"
#include "runtime/status.h"
#include "tools/common/task.h"

namespace rls::tools {

// Most states rendered when the caller asks for all of them (a 30x30 grid has 900).
constexpr int64_t kMaxCalibrationStates = 1024;

// Renders `wanted` evenly spaced states of the task (Task::state order; 0: every state, at most
// kMaxCalibrationStates) into frames, kFrameBytes each; *count says how many, *total how many
// states the task has.
Status render_task_states(const TaskChoice& task, int64_t wanted, std::vector<uint8_t>* frames,
                          int* count, int* total);

// The whole int8 export: renders the states as above, calibrates (int8_calibration.h) and builds
// the rlsw file into *out; *report and *states say what calibration measured on how many states.
Status build_rlsw_calibrated_on_task(const float* parameters, int actions, const TaskChoice& task,
                                     int64_t wanted, std::vector<uint8_t>* out,
                                     models::CalibrationReport* report, int* states, int* total);

}  // namespace rls::tools
