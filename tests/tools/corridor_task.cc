// The example of docs/DESIGN.md "Adding a task": a one-dimensional corridor of N cells drawn into
// the 84x84 frame, the agent a bright cell on a dim strip, the goal the last cell, two actions
// (LEFT, RIGHT). The whole task is this file: its environment, its teacher (the shared
// TeacherPolicy, recorded by the shared recorder), its TaskModel and its descriptor. A test adds it
// to the registry with register_task(&kCorridorTask); a built-in task would be one line in
// tools/common/task_registry.cc instead.
#include <cstring>
#include <memory>
#include <string>

#include "env/teacher_policy.h"
#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
#include "tools/common/task.h"
#include "tools/common/task_registry.h"

namespace rls::tools {

extern const TaskDescriptor kCorridorTask;  // what register_task() is given

namespace {

constexpr int32_t kMinLength = 2;
constexpr int32_t kMaxLength = 12;  // cells of at least 7 pixels
constexpr int kLeft = 0;
constexpr int kRight = 1;

class Corridor final : public Environment {
 public:
  void set_length(int32_t length) { length_ = length; }
  int action_count() const override { return 2; }
  void reset() override { x_ = 0; }
  // As the grid's: -1 for a bump into the start's wall, 1 and the end of the episode at the goal.
  StepResult step(int action) override {
    if (action != kLeft && action != kRight) return {-1.0f, false};
    if (action == kLeft && x_ == 0) return {-1.0f, false};
    x_ += action == kRight ? 1 : -1;
    return x_ == length_ - 1 ? StepResult{1.0f, true} : StepResult{0.0f, false};
  }
  void observe(uint8_t* frame) const override {
    std::memset(frame, 0, kFrameBytes);
    const int cell = kFrameSide / length_;
    for (int32_t x = 0; x < length_; ++x) {
      const uint8_t shade = x == x_ ? 255 : (x == length_ - 1 ? 160 : 60);
      for (int row = 36; row < 48; ++row)
        std::memset(frame + row * kFrameSide + x * cell + 1, shade, cell - 2);
    }
  }
  int32_t state_id() const override { return x_ + 1; }
  Status restore_state(int64_t state) override {
    if (state < 1 || state > length_) {
      return Status::Error(StatusCode::kOutOfRange, "corridor: state %lld is not 1..%d",
                           static_cast<long long>(state), length_);
    }
    x_ = static_cast<int32_t>(state - 1);
    return Status::Ok();
  }
  int32_t length() const { return length_; }

 private:
  int32_t length_ = kMinLength;
  int32_t x_ = 0;
};

// Right, always: the shortest route.
class CorridorTeacher final : public TeacherPolicy {
 public:
  explicit CorridorTeacher(const Corridor& corridor) : corridor_(corridor) {}
  int action_at(int64_t state) const override {
    return state >= corridor_.length() ? kTeacherAtGoal : kRight;
  }
  int32_t route_length() const override { return corridor_.length() - 1; }

 private:
  const Corridor& corridor_;
};

class CorridorModel final : public TaskModel {
 public:
  Status create(const TaskChoice& choice) override {
    corridor_.set_length(static_cast<int32_t>(choice.numbers.at(0)));
    corridor_.reset();
    return Status::Ok();
  }
  void plan(Plan&) const override {}  // nothing to cache: a frame is drawn in microseconds
  Status bind(Arena&) override { return Status::Ok(); }
  Environment& environment() override { return corridor_; }
  int32_t state_count() const override { return corridor_.length(); }
  int64_t state(int32_t i) const override { return i + 1; }
  const TeacherPolicy* teacher() const override { return &teacher_; }

 private:
  Corridor corridor_;
  CorridorTeacher teacher_{corridor_};
};

std::vector<FlagSpec> corridor_flags() {
  return {{"corridor", "N", "--task corridor: cells of the corridor (2..12; default 5)"}};
}

bool read_corridor(const Flags& flags, TaskChoice* choice) {
  int64_t length = 0;
  if (!flags.integer("corridor", kMinLength, kMaxLength, 5, &length)) return false;
  choice->numbers = {length};
  return true;
}

std::string corridor_description(const TaskChoice& choice) {
  return "corridor " + std::to_string(choice.numbers.at(0));
}

}  // namespace

const TaskDescriptor kCorridorTask = {
    "corridor",
    0,
    corridor_flags,
    read_corridor,
    [] { return std::unique_ptr<TaskModel>(new CorridorModel); },
    corridor_description,
    no_task_arguments,
    [](const TaskChoice& c) { return " task=" + corridor_description(c); },
    [](const TaskChoice& c, bool) {
      return "  \"task\": \"corridor\",\n  \"corridor\": " + std::to_string(c.numbers.at(0)) +
             ",\n";
    },
    [](const TaskChoice& c) {
      return TaskArguments{{"task", corridor_description(c)}};
    },
    [](const TaskChoice& c) { return "the " + corridor_description(c); },
    corridor_description,
    "cell",
    [](const TaskChoice& c) {
      const std::string name = corridor_description(c);
      return TaskRunNames{{"--task", "corridor", "--corridor", std::to_string(c.numbers.at(0))},
                          "corridor",
                          name,
                          crc32_text(rls::crc32(name.data(), name.size())).text};
    },
    scratch_route_length,
};

}  // namespace rls::tools
