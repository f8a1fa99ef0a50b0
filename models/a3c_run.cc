// A3C's learner threads and their rounds, the test sessions on the shared parameters and the
// checkpoint's sections (models/a3c.h).
#include <pthread.h>

#include <chrono>
#include <cstring>

#include "models/a3c.h"

namespace rls::models {
namespace {

constexpr size_t kFrame = static_cast<size_t>(kFrameBytes);

}  // namespace

A3c::~A3c() {
  if (!threads_started_) return;
  {
    std::lock_guard<std::mutex> lock(control_);
    quit_ = true;
  }
  wake_.notify_all();
  for (int i = 0; i < config_.actors; ++i)
    threads_[i].join();
}

Status A3c::start_threads() {
  if (threads_started_) {
    return Status::Error(StatusCode::kFailedPrecondition, "a3c: threads already started");
  }
  if (test_env_ == nullptr) {
    return Status::Error(StatusCode::kFailedPrecondition, "a3c: threads before initialise()");
  }
  // The learners inherit a mask without SIGINT and SIGTERM, so the run's stop handler runs on
  // the thread that started them, the one that reads its flag.
  sigset_t blocked;
  sigset_t previous;
  sigemptyset(&blocked);
  sigaddset(&blocked, SIGINT);
  sigaddset(&blocked, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &blocked, &previous);
  for (int i = 0; i < config_.actors; ++i)
    threads_[i] = std::thread(&A3c::learner_loop, this, i);
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  threads_started_ = true;
  // A thread allocates as it starts; one round that trains nothing lets every learner reach its
  // wait, so those allocations fall before startup ends.
  bool interrupted = false;
  return train_until(0, nullptr, &interrupted);
}

void A3c::learner_loop(int i) {
  uint64_t seen = 0;
  for (;;) {
    int64_t target = 0;
    {
      std::unique_lock<std::mutex> lock(control_);
      wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
      if (quit_) return;
      seen = generation_;
      target = target_;
    }
    Status status;
    while (status.ok() && env_steps_.load(std::memory_order_relaxed) < target &&
           !stop_request_.load(std::memory_order_relaxed)) {
      status = rollout(i);
    }
    std::lock_guard<std::mutex> lock(control_);
    if (!status.ok()) {
      if (error_.ok()) error_ = status;
      stop_request_.store(true);
    }
    if (--running_ == 0) paused_.notify_all();
  }
}

Status A3c::train_until(int64_t env_steps_end, const volatile std::sig_atomic_t* stop,
                        bool* interrupted) {
  *interrupted = false;
  stop_request_.store(false);
  if (!threads_started_) {
    // In turn on this thread: deterministic.
    for (;;) {
      for (int i = 0; i < config_.actors; ++i) {
        if (env_steps_.load() >= env_steps_end) {
          sum_counters();
          return Status::Ok();
        }
        if (stop != nullptr && *stop != 0) {
          *interrupted = true;
          sum_counters();
          return Status::Ok();
        }
        RLS_RETURN_IF_ERROR(rollout(i));
      }
    }
  }
  {
    std::lock_guard<std::mutex> lock(control_);
    target_ = env_steps_end;
    running_ = config_.actors;
    error_ = Status::Ok();
    ++generation_;
  }
  wake_.notify_all();
  std::unique_lock<std::mutex> lock(control_);
  while (running_ > 0) {
    paused_.wait_for(lock, std::chrono::milliseconds(20));
    if (stop != nullptr && *stop != 0) stop_request_.store(true);
  }
  RLS_RETURN_IF_ERROR(error_);
  *interrupted = stop_request_.load() && env_steps_.load() < env_steps_end;
  sum_counters();
  return Status::Ok();
}

void A3c::sum_counters() {
  A2cCounters sum;
  for (int i = 0; i < config_.actors; ++i) {
    const A2cCounters& c = counters_[i];
    sum.env_steps += c.env_steps;
    sum.updates += c.updates;
    sum.episodes += c.episodes;
    sum.policy_loss += c.policy_loss;
    sum.value_loss += c.value_loss;
    sum.entropy += c.entropy;
    sum.grad_norm += c.grad_norm;
    sum.statistic_count += c.statistic_count;
  }
  total_ = sum;
}

void A3c::reset_statistics() {
  for (int i = 0; i < config_.actors; ++i) {
    A2cCounters& c = counters_[i];
    c.policy_loss = c.value_loss = c.entropy = c.grad_norm = 0;
    c.statistic_count = 0;
  }
  sum_counters();
}

A3cLockCost A3c::lock_cost() const {
  A3cLockCost sum;
  for (int i = 0; i < config_.actors; ++i) {
    sum.acquisitions += cost_[i].acquisitions;
    sum.contended += cost_[i].contended;
    sum.wait_seconds += cost_[i].wait_seconds;
    sum.busy_seconds += cost_[i].busy_seconds;
  }
  return sum;
}

Status A3c::test_session(int max_steps, bool sampled, bool* success, int* steps_taken) {
  Environment& env = *test_env_;
  env.reset();
  *success = false;
  const int history = config_.history;
  const size_t stack_bytes = static_cast<size_t>(history) * kFrame;
  const uint8_t* frames[layers::kMaxHistory];
  for (int c = 0; c < history; ++c)
    frames[c] = test_history_ + static_cast<size_t>(c) * kFrame;
  env.observe(test_history_);
  for (int c = 1; c < history; ++c)
    std::memcpy(test_history_ + static_cast<size_t>(c) * kFrame, test_history_, kFrame);
  int steps = 0;
  while (steps < max_steps) {
    float outputs[17];
    RLS_RETURN_IF_ERROR(shared_.forward_one(frames, outputs, scratch_, scratch_bytes_));
    const int action =
        sampled ? actor_critic::sample_action(outputs, config_.actions, main_streams_[kTest])
                : actor_critic::greedy_action(outputs, config_.actions);
    const StepResult result = env.step(action);
    ++steps;
    if (result.terminal) {
      *success = result.reward > 0.0f;
      break;
    }
    std::memmove(test_history_, test_history_ + kFrame, stack_bytes - kFrame);
    env.observe(test_history_ + stack_bytes - kFrame);
  }
  if (steps_taken != nullptr) *steps_taken = steps;
  return Status::Ok();
}

int A3c::state_sections(StateSection* out) {
  static_assert(sizeof(progress_) == kProgressBytes, "read_a3c_networks reads this section");
  const size_t actors = static_cast<size_t>(config_.actors);
  const size_t stack = static_cast<size_t>(config_.history) * kFrame;
  int n = 0;
  auto add = [&](const char* name, void* data, size_t bytes) { out[n++] = {name, data, bytes}; };
  add("progress", &progress_, sizeof(progress_));
  add("counters", counters_, actors * sizeof(A2cCounters));
  add("streams", main_streams_, sizeof(main_streams_));
  add("learner_streams", streams_, actors * sizeof(Rng));
  add("shared.parameters", shared_parameters_, shared_.parameter_count() * sizeof(float));
  add("shared.optimizer.state", optimizer_.state(), optimizer_.state_count() * sizeof(float));
  if (config_.shaping) {
    add("p.parameters", p_.parameters(), p_.parameter_count() * sizeof(float));
    add("learner_potential", potential_, actors * sizeof(float));
  }
  add("learner_env_state", env_state_, actors * sizeof(int64_t));
  add("learner_history", history_, actors * stack);
  return n;
}

Status A3c::check_loaded_state() {
  if (progress_.potential_trained < 0 || progress_.potential_trained > 1 ||
      (progress_.potential_trained == 1 && !config_.shaping)) {
    return Status::Error(StatusCode::kDataLoss,
                         "a3c checkpoint: P trained %d: not a state a run reaches",
                         progress_.potential_trained);
  }
  int64_t steps = 0;
  for (int i = 0; i < config_.actors; ++i) {
    const A2cCounters& c = counters_[i];
    if (c.env_steps < 0 || c.updates < 0 || c.episodes < 0 || c.statistic_count < 0) {
      return Status::Error(StatusCode::kDataLoss, "a3c checkpoint: learner %d's counters negative",
                           i);
    }
    steps += c.env_steps;
    RLS_RETURN_IF_ERROR(envs_[i]->restore_state(env_state_[i]));
    if (progress_.potential_trained == 1) {
      RLS_RETURN_IF_ERROR(learners_[i].p.copy_parameters_from(p_));
    }
  }
  env_steps_.store(steps);
  sum_counters();
  return Status::Ok();
}

}  // namespace rls::models
