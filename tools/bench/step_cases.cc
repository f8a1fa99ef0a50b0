#include "tools/bench/step_cases.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "kernels/kernel_path.h"
#include "models/agent.h"
#include "models/export/rlsw_writer.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/weight_file.h"
#include "tools/bench/gemm_cases.h"

namespace rls::tools::bench {
namespace {

bool report(const char* what, const Status& status) {
  if (!status.ok()) std::fprintf(stderr, "rlshape-bench: %s: %s\n", what, status.message());
  return status.ok();
}

// An agent in its own exactly-planned region, as rlshape-sim builds one, whose replay holds
// `frames` distinct random frames chained into transitions (s' of one is s of the next). With a
// history of K frames each state is the stack of its frame and the K - 1 before it.
class BenchAgent {
 public:
  Status create(bool shaping, int frames, int history) {
    frames_ = frames;
    config_.shaping = shaping;
    config_.history = history;
    config_.replay.capacity = frames;
    config_.replay.frame_capacity = frames + 1;
    config_.replay.stack_capacity = history > 1 ? frames + 1 : 0;
    // A static period no run reaches: the PyTorch peer never refreshes its target either, and a
    // 6.7 MB copy now and then would only add noise.
    config_.target_update = models::TargetUpdate::kStatic;
    config_.target_period = int64_t{1} << 40;
    // With Q' never copied the target cache would soon skip Q'(s') altogether: the step timed
    // here is every GEMM of a step, as the peer runs it.
    config_.cache_target_values = false;
    if (shaping) config_.max_demonstrations = 1;  // P is planned; its training is not timed
    plan_ = std::make_unique<Plan>();
    models::Agent::plan(config_, *plan_);
    RLS_RETURN_IF_ERROR(plan_->status());
    region_ = AlignedBuffer(plan_->total_bytes());
    if (region_.data() == nullptr) {
      return Status::Error(StatusCode::kOutOfMemory, "bench: no host memory for the arena");
    }
    arena_ = Arena(region_.data(), plan_->total_bytes());
    agent_ = std::make_unique<models::Agent>();
    RLS_RETURN_IF_ERROR(agent_->bind(config_, arena_));
    if (shaping) {
      potential_scratch_bytes_ = models::Network::scratch_bytes(agent_->p().config());
      potential_scratch_ = AlignedBuffer(potential_scratch_bytes_);
    }
    return Status::Ok();
  }

  // Re-initialises the agent from its seed and refills the replay; the same seed gives the same
  // frames, transitions and potentials whatever the thread count.
  Status fill(uint64_t seed) {
    RLS_RETURN_IF_ERROR(agent_->initialise());
    models::Replay& replay = agent_->replay();
    Rng rng(seed, 99);
    std::vector<uint8_t> frame(kFrameBytes);
    std::vector<uint32_t> slots(static_cast<size_t>(frames_));
    for (int i = 0; i < frames_; ++i) {
      for (uint8_t& pixel : frame)
        pixel = static_cast<uint8_t>(rng.next_u32() >> 24);
      bool is_new = false;
      RLS_RETURN_IF_ERROR(replay.acquire_frame(frame.data(), &slots[i], &is_new));
    }
    if (config_.history > 1) RLS_RETURN_IF_ERROR(stack_states(&slots));
    if (config_.shaping) RLS_RETURN_IF_ERROR(cache_potentials(slots));
    for (int i = 0; i + 1 < frames_; ++i) {
      const int32_t action = static_cast<int32_t>(rng.uniform_below(4));
      const float reward = static_cast<float>(static_cast<int>(rng.uniform_below(3)) - 1);
      replay.add(slots[i], action, reward, false, slots[i + 1]);
    }
    // The transitions hold their states now; drop the pins taken while storing them.
    for (uint32_t slot : slots)
      replay.release_state(slot);
    return Status::Ok();
  }

  models::Agent& agent() { return *agent_; }
  const models::AgentConfig& config() const { return config_; }

  uint32_t weights_crc() const {
    const size_t bytes = agent_->q().parameter_count() * sizeof(float);
    const uint32_t crc = crc32(agent_->q().parameters(), bytes);
    return crc32(agent_->q_target().parameters(), bytes, crc);
  }

 private:
  // Frame slots to the stacks of one long episode: state i is frames i - K + 1 .. i, the first
  // frame repeated before the start. The stacks pin their frames; the frames' own pins go.
  Status stack_states(std::vector<uint32_t>* slots) {
    models::Replay& replay = agent_->replay();
    const int history = config_.history;
    const std::vector<uint32_t> frames = *slots;
    for (int i = 0; i < frames_; ++i) {
      uint32_t stack[models::kMaxReplayHistory];
      for (int c = 0; c < history; ++c) {
        const int j = i - (history - 1 - c);
        stack[c] = frames[static_cast<size_t>(j < 0 ? 0 : j)];
      }
      bool is_new = false;
      RLS_RETURN_IF_ERROR(replay.acquire_stack(stack, &(*slots)[static_cast<size_t>(i)], &is_new));
    }
    for (uint32_t slot : frames)
      replay.release_frame(slot);
    return Status::Ok();
  }

  // max_a P(state), once per state at insertion, as the agent does (P is frozen).
  Status cache_potentials(const std::vector<uint32_t>& slots) {
    models::Network& p = agent_->p();
    models::Replay& replay = agent_->replay();
    const int batch = 32;
    const int actions = config_.actions;
    std::vector<float> values(static_cast<size_t>(batch) * actions);
    for (size_t first = 0; first < slots.size(); first += batch) {
      const int count =
          static_cast<int>(slots.size() - first < size_t{32} ? slots.size() - first : 32);
      const int history = config_.history;
      const uint8_t* frames[32 * models::kMaxReplayHistory];
      for (int b = 0; b < count; ++b)
        replay.state_frames(slots[first + b], frames + b * history);
      RLS_RETURN_IF_ERROR(p.forward(frames, count, values.data(), potential_scratch_.data(),
                                    potential_scratch_bytes_));
      for (int b = 0; b < count; ++b) {
        float best = values[static_cast<size_t>(b) * actions];
        for (int a = 1; a < actions; ++a)
          best = std::max(best, values[static_cast<size_t>(b) * actions + a]);
        replay.set_potential(slots[first + b], best);
      }
    }
    return Status::Ok();
  }

  models::AgentConfig config_;
  int frames_ = 0;
  std::unique_ptr<Plan> plan_;
  AlignedBuffer region_;
  Arena arena_;
  std::unique_ptr<models::Agent> agent_;
  AlignedBuffer potential_scratch_;
  size_t potential_scratch_bytes_ = 0;
};

constexpr uint64_t kSeed = 2017;

// The step's parts on the agent's own networks, with a scratch of the size the agent plans.
bool time_breakdown(const TimingOptions& options, BenchAgent& bench, StepBreakdown* out) {
  models::Agent& agent = bench.agent();
  models::Replay& replay = agent.replay();
  const size_t scratch_bytes = std::max(models::Network::scratch_bytes(agent.q().config()),
                                        models::Network::scratch_bytes(agent.q_target().config()));
  AlignedBuffer scratch(scratch_bytes);
  const int batch = bench.config().batch;
  const int actions = bench.config().actions;
  models::TransitionBatch sample;
  Rng rng(kSeed, 5);
  if (!report("replay sample", replay.sample(batch, rng, &sample))) return false;
  std::vector<float> q(static_cast<size_t>(batch) * actions);
  std::vector<float> grad_q(q.size());
  fill_uniform(grad_q.data(), grad_q.size(), rng);
  Status status;
  bool ok = false;
  auto time = [&](const char* what, auto&& call) {
    const Timing t = time_median(
        options,
        [&] {
          status = call();
          return status.ok();
        },
        &ok);
    if (!ok) report(what, status);
    return t.median_ms;
  };
  out->target_forward = time("target forward", [&] {
    return agent.q_target().forward(sample.next_frames, batch, q.data(), scratch.data(),
                                    scratch_bytes);
  });
  if (!ok) return false;
  out->online_forward = time("online forward", [&] {
    return agent.q().forward(sample.frames, batch, q.data(), scratch.data(), scratch_bytes);
  });
  if (!ok) return false;
  out->backward = time(
      "backward", [&] { return agent.q().backward(grad_q.data(), scratch.data(), scratch_bytes); });
  if (!ok) return false;
  out->optimiser = time("optimiser", [&] {
    return agent.q_optimizer().step(agent.q().parameters(), agent.q().gradients());
  });
  return ok;
}

// The agent planned and bound under the active path and runner, its replay filled.
bool prepare_agent(bool shaping, const StepOptions& step_options, BenchAgent* bench) {
  return report("agent",
                bench->create(shaping, step_options.replay_frames, step_options.history)) &&
         report("replay fill", bench->fill(kSeed));
}

// The median of whole gradient steps; *ok false (and `what` reported) if a step failed.
Timing time_gradient_step(const TimingOptions& options, BenchAgent& bench, const char* what,
                          bool* ok) {
  Status status;
  const Timing timing = time_median(
      options,
      [&] {
        status = bench.agent().gradient_step(nullptr);
        return status.ok();
      },
      ok);
  if (!*ok) report(what, status);
  return timing;
}

// Shaping off, one thread, on AVX2+FMA; the active path is restored after.
bool time_avx2_step(const TimingOptions& options, const StepOptions& step_options,
                    StepResults* results) {
  const kernels::PathScope avx2(kernels::KernelPath::kAvx2Fma);
  if (!report("avx2+fma path", avx2.status())) return false;
  // Planned under the path: its scratch sizes may differ.
  BenchAgent bench;
  bool ok = prepare_agent(false, step_options, &bench);
  if (ok) {
    const Timing timing = time_gradient_step(options, bench, "gradient step on avx2+fma", &ok);
    results->step_avx2_ms = timing.median_ms;
    results->step_avx2_cpu_ms = timing.cpu_median_ms;
  }
  return ok;
}

}  // namespace

bool run_step_cases(const TimingOptions& options, const StepOptions& step_options,
                    ParallelRunner* pool, StepResults* results) {
  results->determinism_steps = step_options.determinism_steps;
  for (int shaping = 0; shaping < 2; ++shaping) {
    for (int t = 0; t < 2; ++t) {
      // The runner before planning: the agent's scratch is sized for its workers.
      kernels::set_parallel_runner(t == 0 ? nullptr : pool);
      BenchAgent bench;
      bool ok = prepare_agent(shaping == 1, step_options, &bench);
      if (ok) {
        const Timing timing = time_gradient_step(options, bench, "gradient step", &ok);
        (shaping == 1 ? results->step_shaping_ms : results->step_ms)[t] = timing.median_ms;
        if (t == 0) {
          (shaping == 1 ? results->step_shaping_cpu_ms : results->step_cpu_ms) =
              timing.cpu_median_ms;
        }
      }
      // The parts are the same with shaping on (the potentials are read, not computed).
      if (ok && shaping == 0) ok = time_breakdown(options, bench, &results->breakdown[t]);
      if (ok && step_options.determinism_steps > 0) {
        ok = report("replay fill", bench.fill(kSeed));
        for (int i = 0; ok && i < step_options.determinism_steps; ++i)
          ok = report("gradient step", bench.agent().gradient_step(nullptr));
        results->weights_crc[shaping][t] = bench.weights_crc();
      }
      kernels::set_parallel_runner(nullptr);
      if (!ok) return false;
    }
  }
  const Avx2Figures avx2 = avx2_side_by_side();
  if (avx2 == Avx2Figures::kSame) {
    results->step_avx2_ms = results->step_ms[0];
    results->step_avx2_cpu_ms = results->step_cpu_ms;
  } else if (avx2 == Avx2Figures::kMeasured && !time_avx2_step(options, step_options, results)) {
    return false;
  }
  if (step_options.determinism_steps > 0) {
    results->checked = true;
    results->deterministic = results->weights_crc[0][0] == results->weights_crc[0][1] &&
                             results->weights_crc[1][0] == results->weights_crc[1][1];
  }
  return true;
}

bool run_inference_cases(const TimingOptions& options, int history, ParallelRunner* pool,
                         InferenceResults* results) {
  const models::NetworkConfig config{1, 4, false, history};
  std::vector<float> q[2] = {std::vector<float>(4), std::vector<float>(4)};
  for (int t = 0; t < 2; ++t) {
    kernels::set_parallel_runner(t == 0 ? nullptr : pool);
    Plan plan;
    models::Network::plan(config, "q", plan);
    const size_t scratch_bytes = models::Network::scratch_bytes(config);
    plan.add("q.scratch", scratch_bytes);
    bool ok = report("inference plan", plan.status());
    AlignedBuffer region(plan.total_bytes());
    Arena arena(region.data(), plan.total_bytes());
    models::Network network;
    void* scratch = nullptr;
    ok = ok && report("inference bind", network.bind(config, "q", arena)) &&
         report("inference scratch", arena.allocate("q.scratch", scratch_bytes, 64, &scratch));
    if (ok) {
      Rng rng(kSeed, 1);
      network.initialise(rng);
      // K distinct frames: one input of the history.
      std::vector<uint8_t> frame(static_cast<size_t>(kFrameBytes) * history);
      for (uint8_t& pixel : frame)
        pixel = static_cast<uint8_t>(rng.next_u32() >> 24);
      const uint8_t* frames[models::kMaxReplayHistory];
      for (int c = 0; c < history; ++c)
        frames[c] = frame.data() + static_cast<size_t>(c) * kFrameBytes;
      Status status;
      const Timing timing = time_median(
          options,
          [&] {
            status = network.forward_one(frames, q[t].data(), scratch, scratch_bytes);
            return status.ok();
          },
          &ok);
      if (!ok) report("inference", status);
      results->ms[t] = timing.median_ms;
      if (t == 0) results->cpu_ms = timing.cpu_median_ms;
    }
    kernels::set_parallel_runner(nullptr);
    if (!ok) return false;
  }
  results->threads_identical = std::memcmp(q[0].data(), q[1].data(), 4 * sizeof(float)) == 0;

  // The same network as flat files, through InferenceNetwork (what a controller runs).
  std::vector<float> parameters(models::Network::parameter_count(4, 1));
  {
    Rng rng(kSeed, 1);
    Plan plan;
    models::Network::plan(config, "p", plan);
    AlignedBuffer region(plan.total_bytes());
    Arena arena(region.data(), plan.total_bytes());
    models::Network network;
    if (!report("file inference bind", network.bind(config, "p", arena))) return false;
    network.initialise(rng);
    std::memcpy(parameters.data(), network.parameters(), parameters.size() * sizeof(float));
  }
  std::vector<uint8_t> frame(kFrameBytes);
  Rng pixels(kSeed, 2);
  for (uint8_t& pixel : frame)
    pixel = static_cast<uint8_t>(pixels.next_u32() >> 24);
  for (int d = 0; d < 2; ++d) {
    std::vector<uint8_t> bytes;
    if (!report("file inference export",
                models::build_rlsw(parameters.data(), 4,
                                   d == 0 ? WeightDtype::kF32 : WeightDtype::kS8, &bytes))) {
      return false;
    }
    AlignedBuffer file_bytes(bytes.size());
    std::memcpy(file_bytes.data(), bytes.data(), bytes.size());
    WeightFile file;
    if (!report(
            "file inference open",
            WeightFile::open(static_cast<const uint8_t*>(file_bytes.data()), bytes.size(), &file)))
      return false;
    Plan plan;
    models::InferenceNetwork::plan(file, "q", plan);
    if (!report("file inference plan", plan.status())) return false;
    AlignedBuffer region(plan.total_bytes());
    Arena arena(region.data(), plan.total_bytes());
    models::InferenceNetwork net;
    if (!report("file inference bind", net.bind(file, "q", arena))) return false;
    float values[4];
    Status status;
    bool ok = true;
    const Timing timing = time_median(
        options,
        [&] {
          status = net.forward(frame.data(), values);
          return status.ok();
        },
        &ok);
    if (!ok) return report("file inference", status);
    results->file_ms[d] = timing.median_ms;
    results->file_cpu_ms[d] = timing.cpu_median_ms;
  }
  return true;
}

}  // namespace rls::tools::bench
