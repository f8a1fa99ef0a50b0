#include "tools/bench/epoch_cases.h"

#include <algorithm>
#include <cstdio>
#include <memory>

#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "kernels/kernel_path.h"
#include "models/agent.h"
#include "models/checkpoint.h"
#include "models/protocol.h"
#include "runtime/arena.h"
#include "runtime/byte_stream.h"
#include "runtime/crc32.h"
#include "runtime/host/thread_pool.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/run_options.h"

namespace rls::tools::bench {
namespace {

constexpr const char* kWhat = "rlshape-bench epoch";

bool report(const char* what, const Status& status) {
  if (!status.ok()) std::fprintf(stderr, "%s: %s: %s\n", kWhat, what, status.message());
  return status.ok();
}

// A checkpoint kept in memory (the bench may use the heap outside its timed regions).
class VectorSink final : public ByteSink {
 public:
  Status write(const void* data, size_t bytes) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    return Status::Ok();
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// One run as rlshape-sim train builds it.
class EpochRun {
 public:
  // `flags`: train flags (without --out). Parsed by train's own parser, so every default is
  // train's.
  Status create(std::vector<std::string> flags) {
    flags.insert(flags.begin(), "epoch");
    std::vector<char*> argv;
    for (std::string& flag : flags)
      argv.push_back(flag.data());
    tools::Flags parsed(kWhat, tools::run_flag_specs(false));
    if (!parsed.parse(static_cast<int>(argv.size()), argv.data()) ||
        !tools::read_run_options(parsed, &options_)) {
      return Status::Error(StatusCode::kInvalidArgument, "bad run options (printed above)");
    }
    RLS_RETURN_IF_ERROR(GridNav::create(options_.task.grid, &grid_));
    // The pool before the plan: the kernels' scratch counts its workers.
    RLS_RETURN_IF_ERROR(pool_.start(options_.threads));
    kernels::set_parallel_runner(&pool_);
    plan_ = std::make_unique<Plan>();
    models::Agent::plan(options_.agent, *plan_);
    GridNav::plan_frame_cache(options_.task.grid, *plan_);
    RLS_RETURN_IF_ERROR(plan_->status());
    region_ = AlignedBuffer(plan_->total_bytes());
    if (region_.data() == nullptr) {
      return Status::Error(StatusCode::kOutOfMemory, "no host memory for the %zu B arena",
                           plan_->total_bytes());
    }
    arena_ = Arena(region_.data(), plan_->total_bytes());
    agent_ = std::make_unique<models::Agent>();
    RLS_RETURN_IF_ERROR(agent_->bind(options_.agent, arena_));
    RLS_RETURN_IF_ERROR(grid_.bind_frame_cache(arena_));
    fields_ = tools::checkpoint_task_fields(options_);
    return Status::Ok();
  }

  // P on the teacher's demonstrations, as train does before its first epoch.
  Status train_potential() {
    int32_t count = 0;
    RLS_RETURN_IF_ERROR(collect_demonstrations(
        grid_, options_.demo_episodes, agent_->demonstration_frames(),
        agent_->demonstration_actions(), options_.agent.max_demonstrations, &count));
    // A history needs the episodes' starts: every episode is the teacher's route from the start.
    uint8_t* starts = agent_->demonstration_episode_starts();
    const int32_t route = count / options_.demo_episodes;
    for (int32_t i = 0; starts != nullptr && i < count; ++i)
      starts[i] = i % route == 0 ? 1 : 0;
    models::PotentialReport ignored;
    return agent_->train_potential(count, &ignored);
  }

  Status epoch(models::EpochResult* result) {
    return models::run_epoch(*agent_, grid_, options_.protocol, protocol_, nullptr, result);
  }

  Status save(VectorSink* sink) const {
    return models::save_checkpoint(*agent_, protocol_, fields_.data(),
                                   static_cast<int>(fields_.size()), *sink);
  }
  Status load(const std::vector<uint8_t>& bytes) {
    BufferSource source(bytes.data(), bytes.size());
    return models::load_checkpoint(*agent_, &protocol_, fields_.data(),
                                   static_cast<int>(fields_.size()), source);
  }

  uint32_t weights_crc() const {
    const size_t bytes = agent_->q().parameter_count() * sizeof(float);
    return crc32(agent_->q_target().parameters(), bytes, crc32(agent_->q().parameters(), bytes));
  }
  const models::Agent& agent() const { return *agent_; }

  ~EpochRun() { kernels::set_parallel_runner(nullptr); }

 private:
  tools::RunOptions options_;
  GridNav grid_;
  ThreadPool pool_;
  std::unique_ptr<Plan> plan_;
  AlignedBuffer region_;
  Arena arena_;
  std::unique_ptr<models::Agent> agent_;
  std::vector<models::CheckpointField> fields_;
  models::ProtocolState protocol_;
};

std::vector<std::string> run_flags(const EpochOptions& options, const EpochCase& c) {
  std::vector<std::string> flags = {"--grid",
                                    std::to_string(c.grid),
                                    "--shaping",
                                    "on",
                                    "--steps-per-epoch",
                                    std::to_string(options.steps),
                                    "--threads",
                                    std::to_string(c.threads),
                                    "--p-epochs",
                                    std::to_string(options.p_epochs)};
  if (c.low_epsilon) flags.insert(flags.end(), {"--eps-start", "0.1", "--eps-end", "0.1"});
  if (options.history > 1)
    flags.insert(flags.end(), {"--history", std::to_string(options.history)});
  return flags;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Times the run's next epoch `repeats` times, each from the state in `saved`; fills c.
bool time_epoch(const EpochOptions& options, const std::vector<uint8_t>& saved, EpochRun& run,
                EpochCase* c) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < options.repeats; ++r) {
    if (!report("restoring the warm state", run.load(saved))) return false;
    const models::AgentCounters before = run.agent().counters();
    c->epsilon_start = run.agent().epsilon();
    models::EpochResult result;
    const double start = now_ms();
    const double cpu_start = thread_cpu_ms();
    const Status status = run.epoch(&result);
    cpu.push_back((thread_cpu_ms() - cpu_start) * 1e-3);
    wall.push_back((now_ms() - start) * 1e-3);
    if (!report("timed epoch", status)) return false;
    c->epsilon_end = result.epsilon;
    c->grad_steps = result.grad_steps - before.grad_steps;
    c->target_updates = result.target_updates - before.target_updates;
    c->test_success = result.test_success;
    const uint32_t crc = run.weights_crc();
    if (r > 0 && crc != c->weights_crc) c->repeats_identical = false;
    c->weights_crc = crc;
    std::fprintf(stderr,
                 "%s: %s: %.2f s (epsilon %.3f to %.3f, %lld gradient steps, %lld target "
                 "updates)\n",
                 kWhat, c->key.c_str(), wall.back(), static_cast<double>(c->epsilon_start),
                 static_cast<double>(c->epsilon_end), static_cast<long long>(c->grad_steps),
                 static_cast<long long>(c->target_updates));
  }
  c->seconds = median(wall);
  if (c->threads == 1) c->cpu_seconds = median(cpu);
  return true;
}

// Builds a run, trains P, runs the warm-up epochs and saves the state before the timed epoch.
bool warm_up(const EpochOptions& options, const EpochCase& c, EpochRun& run,
             std::vector<uint8_t>* saved) {
  if (!report("set-up", run.create(run_flags(options, c))) ||
      !report("training P", run.train_potential())) {
    return false;
  }
  for (int e = 0; e < options.warmup_epochs; ++e) {
    models::EpochResult result;
    const double start = now_ms();
    if (!report("warm-up epoch", run.epoch(&result))) return false;
    std::fprintf(stderr, "%s: %dx%d%s: warm-up epoch %d of %d, %.1f s\n", kWhat, c.grid, c.grid,
                 c.low_epsilon ? " epsilon 0.1" : "", e + 1, options.warmup_epochs,
                 (now_ms() - start) * 1e-3);
  }
  VectorSink sink;
  if (!report("saving the warm state", run.save(&sink))) return false;
  *saved = sink.bytes();
  return true;
}

EpochCase make_case(const char* key, int grid, int threads, bool low_epsilon) {
  EpochCase c;
  c.key = key;
  c.grid = grid;
  c.threads = threads;
  c.low_epsilon = low_epsilon;
  return c;
}

}  // namespace

bool run_epoch_cases(const EpochOptions& options, EpochResults* results) {
  results->options = options;
  results->cases = {make_case("epoch_s_5x5_1t", 5, 1, false),
                    make_case("epoch_s_15x15_1t", 15, 1, false),
                    make_case("epoch_s_15x15_2t", 15, 2, false),
                    make_case("epoch_s_15x15_eps01_1t", 15, 1, true)};
  std::vector<uint8_t> saved_15x15;
  for (EpochCase& c : results->cases) {
    std::vector<uint8_t> saved;
    const bool second_of_15x15 = c.grid == 15 && c.threads == 2;
    {
      EpochRun run;
      if (second_of_15x15) {
        // The 1-thread run's warm state, loaded into a run built for 2 threads.
        if (!report("set-up", run.create(run_flags(options, c)))) return false;
        saved = saved_15x15;
      } else if (!warm_up(options, c, run, &saved)) {
        return false;
      }
      if (!time_epoch(options, saved, run, &c)) return false;
    }
    if (c.grid == 15 && c.threads == 1 && !c.low_epsilon) saved_15x15 = std::move(saved);
  }
  const EpochCase* one = find_epoch_case(*results, "epoch_s_15x15_1t");
  const EpochCase* two = find_epoch_case(*results, "epoch_s_15x15_2t");
  results->checked = true;
  results->threads_identical =
      one->weights_crc == two->weights_crc && one->grad_steps == two->grad_steps &&
      one->target_updates == two->target_updates && one->test_success == two->test_success;
  return true;
}

const EpochCase* find_epoch_case(const EpochResults& results, const std::string& key) {
  for (const EpochCase& c : results.cases) {
    if (c.key == key) return &c;
  }
  return nullptr;
}

}  // namespace rls::tools::bench
