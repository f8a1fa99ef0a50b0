#include "tools/common/task_calibration.h"

#include <algorithm>
#include <memory>
#include <string>

#include "models/export/rlsw_writer.h"
#include "runtime/environment.h"

namespace rls::tools {

Status render_task_states(const TaskChoice& choice, int64_t wanted, std::vector<uint8_t>* frames,
                          int* count, int* total) {
  if (frames == nullptr || count == nullptr || total == nullptr || wanted < 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibration states: %lld wanted (>= 0), non-null outputs",
                         static_cast<long long>(wanted));
  }
  // No cache bound: each state is rendered as it is observed (once each here).
  auto task = std::make_unique<Task>();
  RLS_RETURN_IF_ERROR(task->create(choice));
  const int64_t states = task->state_count();
  if (wanted > states) {
    const std::string what = choice.task->states(choice);
    return Status::Error(
        StatusCode::kInvalidArgument, "--calibration-states %lld: the %s has %lld states",
        static_cast<long long>(wanted), what.c_str(), static_cast<long long>(states));
  }
  const int64_t n = wanted > 0 ? wanted : std::min(states, kMaxCalibrationStates);
  frames->assign(static_cast<size_t>(n) * kFrameBytes, 0);
  for (int64_t i = 0; i < n; ++i) {
    // States spread evenly (all of them when n == states); on the grid, cells 1 + i * cells / n.
    RLS_RETURN_IF_ERROR(task->place_state(static_cast<int32_t>(i * states / n)));
    task->environment().observe(frames->data() + static_cast<size_t>(i) * kFrameBytes);
  }
  *count = static_cast<int>(n);
  *total = static_cast<int>(states);
  return Status::Ok();
}

Status build_rlsw_calibrated_on_task(const float* parameters, int actions, const TaskChoice& task,
                                     int64_t wanted, std::vector<uint8_t>* out,
                                     models::CalibrationReport* report, int* states, int* total) {
  if (report == nullptr || states == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "calibrated export: null report or states");
  }
  std::vector<uint8_t> frames;
  RLS_RETURN_IF_ERROR(render_task_states(task, wanted, &frames, states, total));
  models::CalibratedInt8 calibrated;
  RLS_RETURN_IF_ERROR(
      models::calibrate_int8(parameters, actions, frames.data(), *states, &calibrated));
  RLS_RETURN_IF_ERROR(models::build_rlsw_calibrated(parameters, actions, calibrated, out));
  *report = calibrated.report;
  return Status::Ok();
}

}  // namespace rls::tools
