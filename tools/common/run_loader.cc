#include "tools/common/run_loader.h"

#include <cstdlib>
#include <fstream>
#include <utility>

#include "models/a2c_checkpoint.h"
#include "models/a3c.h"
#include "models/a3c_checkpoint.h"
#include "models/checkpoint.h"
#include "runtime/arena.h"
#include "runtime/host/posix_file.h"
#include "runtime/plan.h"
#include "tools/common/flags.h"
#include "tools/common/run_dir.h"
#include "tools/common/run_options.h"

namespace rls::tools {

Status read_saved_options(const std::string& run_dir, const std::string& command, std::FILE* errors,
                          RunOptions* options,
                          std::vector<std::pair<std::string, std::string>>* args) {
  const std::string args_path = RunDir(run_dir).args_file();
  std::ifstream in(args_path);
  if (!in) {
    return Status::Error(StatusCode::kIoError, "%s: cannot read the run's flags (not a run dir?)",
                         args_path.c_str());
  }
  std::vector<std::string> arguments = {"train"};
  std::string line;
  while (std::getline(in, line)) {
    const size_t equals = line.find('=');
    if (equals == std::string::npos) continue;
    if (args != nullptr) args->emplace_back(line.substr(0, equals), line.substr(equals + 1));
    arguments.push_back("--" + line);
  }
  std::vector<char*> argv;
  for (std::string& a : arguments)
    argv.push_back(a.data());
  Flags flags(command, run_flag_specs(true));
  flags.set_error_stream(errors);
  if (!flags.parse(static_cast<int>(argv.size()), argv.data()) ||
      !read_run_options(flags, options)) {
    return Status::Error(StatusCode::kDataLoss, "%s: the run's flags do not parse",
                         args_path.c_str());
  }
  return Status::Ok();
}

namespace {

// The policy of an actor-critic network's parameters: every tensor but the output layer's value
// row (the last row of out.weight, the last element of out.bias).
std::vector<float> policy_parameters(const float* all, int actions, int history) {
  const models::ParameterTensor weight =
      models::Network::tensor(actions + 1, history, models::kTensorCount - 2);
  const models::ParameterTensor bias =
      models::Network::tensor(actions + 1, history, models::kTensorCount - 1);
  const size_t logit_weights =
      weight.offset + static_cast<size_t>(actions) * models::layers::kFc1Out;
  std::vector<float> pi(all, all + logit_weights);
  pi.insert(pi.end(), all + bias.offset, all + bias.offset + actions);
  return pi;
}

// An A2C run: the learner bound with its options and its checkpoint loaded, as --resume does.
Status load_a2c_run(const RunOptions& options, const RunDir& run,
                    const std::vector<models::CheckpointField>& task_fields, LoadedRun* out) {
  Plan plan;
  models::A2c::plan(options.a2c, plan);
  RLS_RETURN_IF_ERROR(plan.status());
  const size_t region_bytes = (plan.total_bytes() + 63) / 64 * 64;
  std::unique_ptr<void, decltype(&std::free)> region(std::aligned_alloc(64, region_bytes),
                                                     &std::free);
  if (!region) {
    return Status::Error(StatusCode::kOutOfMemory, "cannot allocate the %s B learner arena",
                         grouped(region_bytes).text);
  }
  Arena arena(region.get(), plan.total_bytes());
  auto learner = std::make_unique<models::A2c>();
  RLS_RETURN_IF_ERROR(learner->bind(options.a2c, arena));
  const std::string checkpoint_path = run.checkpoint_file();
  FileReader reader;
  RLS_RETURN_IF_ERROR(reader.open(checkpoint_path.c_str()));
  models::A2cProtocolState protocol;
  const Status status = models::load_a2c_checkpoint(*learner, &protocol, task_fields.data(),
                                                    static_cast<int>(task_fields.size()), reader);
  if (!status.ok()) {
    return Status::Error(status.code(), "%s: %s", checkpoint_path.c_str(), status.message());
  }
  out->task = options.task;
  out->algo = Algo::kA2c;
  out->actions = options.a2c.actions;
  out->history = options.a2c.history;
  out->pi = policy_parameters(learner->net().parameters(), out->actions, out->history);
  out->has_potential = options.a2c.shaping && learner->potential_trained();
  if (out->has_potential) {
    const models::Network& p = learner->p();
    out->p.assign(p.parameters(), p.parameters() + p.parameter_count());
  }
  return Status::Ok();
}

// An A3C run: its checkpoint holds the shared actor-critic parameters on A2C's network, read
// without binding the learners (whose environments a resume restores but export and eval never
// step), so its pi and P are an A2C run's.
Status load_a3c_run(const RunOptions& options, const RunDir& run,
                    const std::vector<models::CheckpointField>& task_fields, LoadedRun* out) {
  const models::A2cConfig& config = options.a2c;
  RLS_RETURN_IF_ERROR(models::A3c::validate(config));
  std::vector<float> shared(models::Network::parameter_count(config.actions + 1, config.history));
  std::vector<float> p(
      config.shaping ? models::Network::parameter_count(config.actions, config.history) : 0);
  const std::string checkpoint_path = run.checkpoint_file();
  FileReader reader;
  RLS_RETURN_IF_ERROR(reader.open(checkpoint_path.c_str()));
  bool potential_trained = false;
  const Status status = models::read_a3c_networks(
      config, task_fields.data(), static_cast<int>(task_fields.size()), reader, shared.data(),
      config.shaping ? p.data() : nullptr, &potential_trained);
  if (!status.ok()) {
    return Status::Error(status.code(), "%s: %s", checkpoint_path.c_str(), status.message());
  }
  out->task = options.task;
  out->algo = Algo::kA3c;
  out->actions = config.actions;
  out->history = config.history;
  out->pi = policy_parameters(shared.data(), out->actions, out->history);
  out->has_potential = config.shaping && potential_trained;
  if (out->has_potential) out->p = std::move(p);
  return Status::Ok();
}

}  // namespace

Status load_run(const std::string& run_dir, LoadedRun* out, const std::string& command) {
  const RunDir run(run_dir);
  RunOptions options;
  RLS_RETURN_IF_ERROR(
      read_saved_options(run_dir, command + ": " + run.args_file(), stderr, &options, &out->args));
  const std::vector<models::CheckpointField> task_fields = checkpoint_task_fields(options);
  if (options.algo == Algo::kA2c) return load_a2c_run(options, run, task_fields, out);
  if (options.algo == Algo::kA3c) return load_a3c_run(options, run, task_fields, out);
  Plan plan;
  models::Agent::plan(options.agent, plan);
  RLS_RETURN_IF_ERROR(plan.status());
  const size_t region_bytes = (plan.total_bytes() + 63) / 64 * 64;
  std::unique_ptr<void, decltype(&std::free)> region(std::aligned_alloc(64, region_bytes),
                                                     &std::free);
  if (!region) {
    return Status::Error(StatusCode::kOutOfMemory, "cannot allocate the %s B agent arena",
                         grouped(region_bytes).text);
  }
  Arena arena(region.get(), plan.total_bytes());
  auto agent = std::make_unique<models::Agent>();
  RLS_RETURN_IF_ERROR(agent->bind(options.agent, arena));
  const std::string checkpoint_path = run.checkpoint_file();
  FileReader reader;
  RLS_RETURN_IF_ERROR(reader.open(checkpoint_path.c_str()));
  models::ProtocolState protocol;
  Status status = models::load_checkpoint(*agent, &protocol, task_fields.data(),
                                          static_cast<int>(task_fields.size()), reader);
  if (!status.ok()) {
    return Status::Error(status.code(), "%s: %s", checkpoint_path.c_str(), status.message());
  }
  out->task = options.task;
  out->actions = options.agent.actions;
  // The agent was bound with the run's history (read_run_options reads --history from the args),
  // so its networks' parameters are already in that layout.
  out->history = options.agent.history;
  const models::Network& q = agent->q();
  out->q.assign(q.parameters(), q.parameters() + q.parameter_count());
  out->has_potential = models::uses_potential(options.agent) && agent->potential_trained();
  if (out->has_potential) {
    const models::Network& p = agent->p();
    out->p.assign(p.parameters(), p.parameters() + p.parameter_count());
  }
  return Status::Ok();
}

}  // namespace rls::tools
