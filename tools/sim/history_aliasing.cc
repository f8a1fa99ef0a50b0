#include "tools/sim/history_aliasing.h"

#include <map>
#include <set>
#include <string>
#include <vector>

#include "env/teacher_policy.h"
#include "runtime/environment.h"
#include "runtime/rng.h"

namespace rls::tools::sim {
namespace {

// Frames by content to small ids, so a stack is K integers.
class FrameIds {
 public:
  int id(const uint8_t* frame) {
    const std::string key(reinterpret_cast<const char*>(frame), kFrameBytes);
    const auto found = ids_.find(key);
    if (found != ids_.end()) return found->second;
    const int next = static_cast<int>(ids_.size());
    ids_.emplace(key, next);
    return next;
  }
  int64_t count() const { return static_cast<int64_t>(ids_.size()); }

 private:
  std::map<std::string, int> ids_;
};

// Per stack, the states that showed it and the teacher's actions there.
struct Seen {
  std::set<int64_t> states;
  std::set<int> actions;
};

class Visits {
 public:
  explicit Visits(int history) : history_(history) {}
  // The episode's first frame fills the history, later ones slide it.
  void observe(int frame_id, bool episode_start) {
    if (episode_start) stack_.assign(static_cast<size_t>(history_), frame_id);
    stack_.erase(stack_.begin());
    stack_.push_back(frame_id);
  }
  void visit(int64_t state, int teacher_action) {
    Seen& seen = by_stack_[stack_];
    seen.states.insert(state);
    seen.actions.insert(teacher_action);
    visits_.push_back(stack_);
  }
  StackAliasing summary() const {
    StackAliasing a;
    a.visits = static_cast<int64_t>(visits_.size());
    a.distinct = static_cast<int64_t>(by_stack_.size());
    for (const std::vector<int>& stack : visits_) {
      const Seen& seen = by_stack_.at(stack);
      if (seen.states.size() > 1) ++a.shared;
      if (seen.actions.size() > 1) ++a.conflicting;
    }
    return a;
  }

 private:
  int history_;
  std::vector<int> stack_;
  std::map<std::vector<int>, Seen> by_stack_;
  std::vector<std::vector<int>> visits_;
};

}  // namespace

Status measure_stack_aliasing(Task& task, int history, int64_t walk_steps, int64_t episode_steps,
                              uint64_t seed, AliasingReport* out) {
  if (history < 1 || walk_steps < 0 || episode_steps < 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "aliasing: history %d, walk %lld, episode %lld steps", history,
                         static_cast<long long>(walk_steps), static_cast<long long>(episode_steps));
  }
  Environment& env = task.environment();
  FrameIds frames;
  std::vector<uint8_t> frame(kFrameBytes);
  AliasingReport report;
  report.states = task.state_count();
  for (int32_t i = 0; i < report.states; ++i) {
    RLS_RETURN_IF_ERROR(task.place_state(i));
    env.observe(frame.data());
    frames.id(frame.data());
  }
  report.distinct_views = frames.count();

  // The teacher from every state to the goal (a state it cannot leave is one visit).
  Visits routes(history);
  const int64_t cap = 4 * static_cast<int64_t>(report.states) + 8;
  for (int32_t i = 0; i < report.states; ++i) {
    RLS_RETURN_IF_ERROR(task.place_state(i));
    bool start = true;
    for (int64_t step = 0; step < cap; ++step) {
      const int action = task.teacher_action();
      if (action == kTeacherAtGoal) break;
      env.observe(frame.data());
      routes.observe(frames.id(frame.data()), start);
      start = false;
      routes.visit(env.save_state(), action);
      if (action < 0) break;  // no route from here
      if (env.step(action).terminal) break;
    }
  }
  report.routes = routes.summary();

  Visits walk(history);
  Rng rng(seed, 11);
  env.reset();
  bool start = true;
  int64_t in_episode = 0;
  const uint32_t actions = static_cast<uint32_t>(task.action_count());
  for (int64_t step = 0; step < walk_steps; ++step) {
    env.observe(frame.data());
    walk.observe(frames.id(frame.data()), start);
    walk.visit(env.save_state(), task.teacher_action());
    const StepResult result = env.step(static_cast<int>(rng.uniform_below(actions)));
    start = result.terminal || ++in_episode == episode_steps;
    if (start) {
      env.reset();
      in_episode = 0;
    }
  }
  report.walk = walk.summary();
  *out = report;
  return Status::Ok();
}

}  // namespace rls::tools::sim
