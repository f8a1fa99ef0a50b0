#include "tools/common/grid_calibration.h"

#include <algorithm>

#include "env/grid_nav.h"
#include "runtime/environment.h"
#include "tools/common/rlsw_writer.h"

namespace rls::exporter {

Status render_grid_states(int grid_size, int64_t wanted, std::vector<uint8_t>* frames, int* count) {
  if (frames == nullptr || count == nullptr || wanted < 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibration states: %lld wanted (>= 0), non-null outputs",
                         static_cast<long long>(wanted));
  }
  GridNav grid;
  RLS_RETURN_IF_ERROR(GridNav::create(GridConfig::paper(grid_size), &grid));
  const int64_t cells = grid.cell_count();
  if (wanted > cells) {
    return Status::Error(
        StatusCode::kInvalidArgument, "--calibration-states %lld: the %dx%d grid has %lld states",
        static_cast<long long>(wanted), grid_size, grid_size, static_cast<long long>(cells));
  }
  const int64_t n = wanted > 0 ? wanted : std::min(cells, kMaxCalibrationStates);
  frames->assign(static_cast<size_t>(n) * kFrameBytes, 0);
  for (int64_t i = 0; i < n; ++i) {
    // Cells 1..cells spread evenly (all of them when n == cells).
    const int64_t cell = 1 + i * cells / n;
    int32_t x = 0;
    int32_t y = 0;
    RLS_RETURN_IF_ERROR(grid.cell_position(static_cast<int32_t>(cell), &x, &y));
    RLS_RETURN_IF_ERROR(grid.place(x, y));
    grid.observe(frames->data() + static_cast<size_t>(i) * kFrameBytes);
  }
  *count = static_cast<int>(n);
  return Status::Ok();
}

Status build_rlsw_calibrated_on_grid(const float* parameters, int actions, int grid, int64_t wanted,
                                     std::vector<uint8_t>* out, CalibrationReport* report,
                                     int* states) {
  if (report == nullptr || states == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "calibrated export: null report or states");
  }
  std::vector<uint8_t> frames;
  RLS_RETURN_IF_ERROR(render_grid_states(grid, wanted, &frames, states));
  CalibratedInt8 calibrated;
  RLS_RETURN_IF_ERROR(calibrate_int8(parameters, actions, frames.data(), *states, &calibrated));
  RLS_RETURN_IF_ERROR(build_rlsw_calibrated(parameters, actions, calibrated, out));
  *report = calibrated.report;
  return Status::Ok();
}

}  // namespace rls::exporter
