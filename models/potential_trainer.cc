#include "models/potential_trainer.h"

#include <cmath>

#include "runtime/environment.h"

namespace rls::models {
namespace {

constexpr int kMaxEpochs = 1000000;

// Lasagne's squared_error + mean over a [rows x actions] batch against one-hot targets: returns
// the loss and writes d loss / d q = 2 (q - t) / (rows * actions), the mean's scale included.
// Row r's teacher action is teacher[index[r]].
double one_hot_mse(int rows, int actions, const float* q, const int32_t* teacher,
                   const int32_t* index, float* grad) {
  const double scale = 1.0 / (static_cast<double>(rows) * actions);
  const float grad_scale = static_cast<float>(2.0 * scale);
  double sum = 0.0;
  for (int r = 0; r < rows; ++r) {
    const int32_t target = teacher[index[r]];
    for (int a = 0; a < actions; ++a) {
      const size_t i = static_cast<size_t>(r) * actions + a;
      const float d = q[i] - (a == target ? 1.0f : 0.0f);
      sum += static_cast<double>(d) * d;
      grad[i] = grad_scale * d;
    }
  }
  return sum * scale;
}

int first_argmax(int actions, const float* row) {
  int best = 0;
  for (int a = 1; a < actions; ++a) {
    if (row[a] > row[best]) best = a;
  }
  return best;
}

}  // namespace

Status PotentialTrainer::validate(const PotentialTrainingConfig& config, int max_samples,
                                  int actions, int history) {
  if (config.epochs < 1 || config.epochs > kMaxEpochs) {
    return Status::Error(StatusCode::kInvalidArgument, "potential: epochs %d not in [1, %d]",
                         config.epochs, kMaxEpochs);
  }
  if (config.batch < 1) {
    return Status::Error(StatusCode::kInvalidArgument, "potential: batch %d must be >= 1",
                         config.batch);
  }
  if (max_samples < 1) {
    return Status::Error(StatusCode::kInvalidArgument, "potential: max_samples %d must be >= 1",
                         max_samples);
  }
  NetworkConfig network;
  network.max_batch = config.batch;
  network.actions = actions;
  network.history = history;
  return Network::validate(network);
}

void PotentialTrainer::list_blocks(const PotentialTrainingConfig& config, int max_samples,
                                   int actions, int history, BlockList& blocks) {
  const size_t batch = static_cast<size_t>(config.batch);
  blocks.add("order", static_cast<size_t>(max_samples), &order_);
  blocks.add("batch_frames", batch * static_cast<size_t>(history), &batch_frames_);
  blocks.add("q", batch * static_cast<size_t>(actions), &q_);
  blocks.add("grad_q", batch * static_cast<size_t>(actions), &grad_q_);
}

void PotentialTrainer::plan(const PotentialTrainingConfig& config, int max_samples, int actions,
                            int history, Plan& plan) {
  if (!validate(config, max_samples, actions, history).ok()) {
    plan.add_array("p_train.invalid_config", SIZE_MAX, 2);  // fails the plan with this name
    return;
  }
  Optimizer::plan(config.optimizer, Network::parameter_count(actions, history), "p_train.optimizer",
                  plan);
  // Only the sizes are read: the targets of a sizing object are never written.
  PotentialTrainer sizing;
  BlockList blocks("p_train");
  sizing.list_blocks(config, max_samples, actions, history, blocks);
  blocks.plan(plan);
}

Status PotentialTrainer::bind(const PotentialTrainingConfig& config, int max_samples, int actions,
                              int history, Arena& arena) {
  RLS_RETURN_IF_ERROR(validate(config, max_samples, actions, history));
  if (bound_) {
    return Status::Error(StatusCode::kFailedPrecondition, "potential trainer: bound twice");
  }
  RLS_RETURN_IF_ERROR(optimizer_.bind(config.optimizer, Network::parameter_count(actions, history),
                                      "p_train.optimizer", arena));
  BlockList blocks("p_train");
  list_blocks(config, max_samples, actions, history, blocks);
  RLS_RETURN_IF_ERROR(blocks.bind(arena));
  config_ = config;
  max_samples_ = max_samples;
  actions_ = actions;
  history_ = history;
  bound_ = true;
  return Status::Ok();
}

Status PotentialTrainer::check_samples(const Network& p, const uint8_t* frames,
                                       const uint8_t* episode_starts, const int32_t* actions,
                                       int samples) const {
  if (!bound_) {
    return Status::Error(StatusCode::kFailedPrecondition, "potential trainer: not bound");
  }
  if (p.config().actions != actions_ || p.config().history != history_) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "potential: network has %d actions and %d frames, trainer %d and %d",
                         p.config().actions, p.config().history, actions_, history_);
  }
  if (samples < 1 || samples > max_samples_) {
    return Status::Error(StatusCode::kOutOfRange, "potential: %d samples, room for 1..%d", samples,
                         max_samples_);
  }
  if (frames == nullptr || actions == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "potential: null frames or actions");
  }
  if (history_ > 1 && (episode_starts == nullptr || episode_starts[0] != 1)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "potential: a history of %d frames needs the episodes' starts, the "
                         "first sample beginning one",
                         history_);
  }
  return Status::Ok();
}

void PotentialTrainer::gather(const uint8_t* frames, const uint8_t* episode_starts, int i, int r) {
  const uint8_t** row = batch_frames_ + static_cast<size_t>(r) * history_;
  int j = i;
  row[history_ - 1] = frames + static_cast<size_t>(j) * kFrameBytes;
  for (int c = history_ - 2; c >= 0; --c) {
    if (episode_starts[j] == 0) --j;  // before an episode's start its first frame repeats
    row[c] = frames + static_cast<size_t>(j) * kFrameBytes;
  }
}

Status PotentialTrainer::evaluate(Network& p, const uint8_t* frames, const uint8_t* episode_starts,
                                  const int32_t* actions, int samples, void* scratch,
                                  size_t scratch_bytes, float* loss, float* agreement) {
  RLS_RETURN_IF_ERROR(check_samples(p, frames, episode_starts, actions, samples));
  const int batch = p.config().max_batch < config_.batch ? p.config().max_batch : config_.batch;
  double loss_sum = 0.0;
  int agree = 0;
  for (int start = 0; start < samples; start += batch) {
    const int rows = samples - start < batch ? samples - start : batch;
    for (int r = 0; r < rows; ++r)
      gather(frames, episode_starts, start + r, r);
    RLS_RETURN_IF_ERROR(p.forward(batch_frames_, rows, q_, scratch, scratch_bytes));
    for (int r = 0; r < rows; ++r) {
      const float* row = q_ + static_cast<size_t>(r) * actions_;
      const int32_t target = actions[start + r];
      for (int a = 0; a < actions_; ++a) {
        const double d = static_cast<double>(row[a]) - (a == target ? 1.0 : 0.0);
        loss_sum += d * d;
      }
      if (first_argmax(actions_, row) == target) ++agree;
    }
  }
  if (loss != nullptr) {
    *loss = static_cast<float>(loss_sum / (static_cast<double>(samples) * actions_));
  }
  if (agreement != nullptr) *agreement = static_cast<float>(agree) / static_cast<float>(samples);
  return Status::Ok();
}

Status PotentialTrainer::train(Network& p, const uint8_t* frames, const uint8_t* episode_starts,
                               const int32_t* actions, int samples, Rng& rng, void* scratch,
                               size_t scratch_bytes, PotentialReport* report) {
  RLS_RETURN_IF_ERROR(check_samples(p, frames, episode_starts, actions, samples));
  if (!p.config().trainable || p.gradients() == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "potential: P must be bound with trainable=true");
  }
  if (p.config().max_batch < config_.batch) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "potential: network max_batch %d < training batch %d",
                         p.config().max_batch, config_.batch);
  }
  for (int i = 0; i < samples; ++i) {
    if (actions[i] < 0 || actions[i] >= actions_) {
      return Status::Error(StatusCode::kOutOfRange,
                           "potential: demonstration %d has action %d, allowed 0..%d", i,
                           actions[i], actions_ - 1);
    }
  }

  optimizer_.reset();
  for (int i = 0; i < samples; ++i)
    order_[i] = i;
  const int batch = config_.batch;
  double last_epoch_loss = 0.0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    // Fisher-Yates over the current order, as np.random.shuffle does each epoch.
    for (int i = samples - 1; i > 0; --i) {
      const int j = static_cast<int>(rng.uniform_below(static_cast<uint32_t>(i) + 1u));
      const int32_t t = order_[i];
      order_[i] = order_[j];
      order_[j] = t;
    }
    double epoch_loss = 0.0;
    for (int start = 0; start < samples; start += batch) {
      // The last minibatch is partial, as Lasagne's iterate_minibatches without drop-last.
      const int rows = samples - start < batch ? samples - start : batch;
      for (int r = 0; r < rows; ++r)
        gather(frames, episode_starts, order_[start + r], r);
      RLS_RETURN_IF_ERROR(p.forward(batch_frames_, rows, q_, scratch, scratch_bytes));
      const double loss = one_hot_mse(rows, actions_, q_, actions, order_ + start, grad_q_);
      if (!std::isfinite(loss)) {
        return Status::Error(StatusCode::kOutOfRange,
                             "potential: loss is not finite at epoch %d (learning rate %g too "
                             "high?)",
                             epoch + 1, static_cast<double>(config_.optimizer.learning_rate));
      }
      epoch_loss += loss * rows;
      RLS_RETURN_IF_ERROR(p.backward(grad_q_, scratch, scratch_bytes));
      RLS_RETURN_IF_ERROR(optimizer_.step(p.parameters(), p.gradients()));
    }
    last_epoch_loss = epoch_loss / samples;
  }

  PotentialReport result;
  RLS_RETURN_IF_ERROR(evaluate(p, frames, episode_starts, actions, samples, scratch, scratch_bytes,
                               &result.final_loss, &result.teacher_agreement));
  result.samples = samples;
  result.epochs = config_.epochs;
  result.last_epoch_loss = static_cast<float>(last_epoch_loss);
  result.updates = optimizer_.step_count();
  if (report != nullptr) *report = result;
  return Status::Ok();
}

}  // namespace rls::models
