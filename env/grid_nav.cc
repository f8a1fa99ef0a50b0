#include "env/grid_nav.h"

#include "env/digit_renderer.h"

#include <cstring>

namespace rls {

GridConfig GridConfig::paper(int32_t size) {
  GridConfig config;
  config.size = size;
  config.start_x = 0;
  config.start_y = 0;
  config.goal_x = size - 2;
  config.goal_y = size - 1;
  return config;
}

Status GridConfig::validate() const {
  if (size < kMinSize || size > kMaxSize) {
    return Status::Error(StatusCode::kOutOfRange, "grid: size %d outside %d..%d", size, kMinSize,
                         kMaxSize);
  }
  auto inside = [this](int32_t x, int32_t y) { return x >= 0 && y >= 0 && x < size && y < size; };
  if (!inside(start_x, start_y)) {
    return Status::Error(StatusCode::kOutOfRange, "grid: start (%d,%d) outside the %dx%d grid",
                         start_x, start_y, size, size);
  }
  if (!inside(goal_x, goal_y)) {
    return Status::Error(StatusCode::kOutOfRange, "grid: goal (%d,%d) outside the %dx%d grid",
                         goal_x, goal_y, size, size);
  }
  if (start_x == goal_x && start_y == goal_y) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "grid: start and goal are the same cell (%d,%d)", start_x, start_y);
  }
  return Status::Ok();
}

GridNav::GridNav() : GridNav(GridConfig::paper(5)) {}

GridNav::GridNav(const GridConfig& config) : config_(config) {
  reset();
}

Status GridNav::create(const GridConfig& config, GridNav* out) {
  if (out == nullptr) return Status::Error(StatusCode::kInvalidArgument, "grid: out is null");
  RLS_RETURN_IF_ERROR(config.validate());
  *out = GridNav(config);
  return Status::Ok();
}

void GridNav::reset() {
  x_ = config_.start_x;
  y_ = config_.start_y;
}

StepResult GridNav::step(int action) {
  int32_t next_x = x_;
  int32_t next_y = y_;
  switch (action) {
    case kActionLeft:
      --next_x;
      break;
    case kActionRight:
      ++next_x;
      break;
    case kActionForward:
      ++next_y;
      break;
    case kActionBack:
      --next_y;
      break;
    default:
      return {-1.0f, false};
  }
  if (!inside(next_x, next_y)) return {-1.0f, false};
  x_ = next_x;
  y_ = next_y;
  if (at_goal()) return {1.0f, true};
  return {0.0f, false};
}

void GridNav::observe(uint8_t* frame) const {
  if (frame_cache_ == nullptr) {
    render_cell_number(static_cast<uint32_t>(state_id()), frame);
    return;
  }
  const size_t cell = static_cast<size_t>(state_id() - 1);
  uint8_t* cached = frame_cache_ + cell * kFrameBytes;
  if (frame_rendered_[cell] == 0) {
    render_cell_number(static_cast<uint32_t>(state_id()), cached);
    frame_rendered_[cell] = 1;
  }
  std::memcpy(frame, cached, kFrameBytes);
}

void GridNav::list_frame_cache(int32_t size, BlockList& blocks) {
  const size_t cells = static_cast<size_t>(size) * static_cast<size_t>(size);
  blocks.add("frame_cache", cells, &frame_cache_, kFrameBytes);
  blocks.add("frame_rendered", cells, &frame_rendered_);
}

void GridNav::plan_frame_cache(const GridConfig& config, Plan& plan) {
  // Only the sizes are read: the targets of a sizing object are never written.
  GridNav sizing;
  BlockList blocks("grid");
  sizing.list_frame_cache(config.size, blocks);
  blocks.plan(plan);
}

Status GridNav::bind_frame_cache(Arena& arena) {
  if (frame_cache_ != nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "grid: frame cache bound twice");
  }
  BlockList blocks("grid");
  list_frame_cache(config_.size, blocks);
  const Status status = blocks.bind(arena);
  if (!status.ok()) {
    // Without both blocks the grid renders every frame, as one without a cache does.
    frame_cache_ = nullptr;
    frame_rendered_ = nullptr;
    return status;
  }
  std::memset(frame_rendered_, 0, static_cast<size_t>(cell_count()));
  return Status::Ok();
}

Status GridNav::cell_position(int32_t number, int32_t* x, int32_t* y) const {
  return rls::cell_position("grid", number, config_.size, config_.size, x, y);
}

Status GridNav::place(int32_t x, int32_t y) {
  RLS_RETURN_IF_ERROR(check_inside("grid", x, y, config_.size, config_.size));
  x_ = x;
  y_ = y;
  return Status::Ok();
}

int32_t GridNav::shortest_route_length() const {
  const int32_t dx = config_.goal_x - config_.start_x;
  const int32_t dy = config_.goal_y - config_.start_y;
  return (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy);
}

Status GridNav::restore_state(int64_t state) {
  int32_t x = 0;
  int32_t y = 0;
  RLS_RETURN_IF_ERROR(state_position("grid", state, config_.size, config_.size, &x, &y));
  return place(x, y);
}

}  // namespace rls
