// Supervised training of the potential network P on a teacher's demonstrations (paper Sec. III,
// docs/DESIGN.md): targets are one-hot teacher actions, the output stays linear, the loss is the
// mean squared error (Lasagne's squared_error then mean: over the batch AND the actions), and the
// optimiser is Nesterov momentum SGD, batch 32, 50 epochs over the demonstrations reshuffled each
// epoch. P is frozen afterwards; its max over actions is the shaping potential.
//
// The trainer owns its optimiser state and batch buffers (all planned); the network and the kernel
// scratch belong to the caller. No heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "models/network.h"
#include "models/optimizer.h"
#include "runtime/arena.h"
#include "runtime/block_list.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/status.h"

namespace rls::models {

struct PotentialTrainingConfig {
  int epochs = 50;
  int batch = 32;
  OptimizerConfig optimizer = nesterov_sgd_defaults();
};

struct PotentialReport {
  // MSE of the trained P over every demonstration, from one forward pass after the last update
  // (so it describes the weights that are kept, not an average over a moving epoch).
  float final_loss = 0.0f;
  // Fraction of demonstration states whose argmax P (first maximum) is the teacher's action,
  // from the same pass.
  float teacher_agreement = 0.0f;
  int samples = 0;
  int epochs = 0;
  // Mean minibatch loss over the last training epoch, weighted by minibatch size (what a
  // Lasagne training loop would print), for comparison with final_loss.
  float last_epoch_loss = 0.0f;
  uint64_t updates = 0;  // optimiser steps taken
};

class PotentialTrainer {
 public:
  static Status validate(const PotentialTrainingConfig& config, int max_samples, int actions,
                         int history);
  // Blocks "p_train.*": optimiser state, the shuffled sample order, the batch's frame pointers,
  // outputs, targets' gradient.
  static void plan(const PotentialTrainingConfig& config, int max_samples, int actions, int history,
                   Plan& plan);
  Status bind(const PotentialTrainingConfig& config, int max_samples, int actions, int history,
              Arena& arena);

  // Trains p from scratch state (the optimiser is reset; p's weights are used as they are, so
  // initialise it first). frames: samples * kFrameBytes u8 in recorded order; actions: samples
  // teacher actions. With a history K > 1 a sample is its frame and the K - 1 before it in its
  // episode (the episode's first frame repeated before its start): episode_starts[i] is 1 where
  // sample i begins an episode (starts[0] must be 1); null at K = 1.
  // p must be trainable, have the trainer's actions and history and max_batch >= config.batch.
  // scratch is the kernel scratch for p (Network::scratch_bytes of p's config). report may be
  // null.
  Status train(Network& p, const uint8_t* frames, const uint8_t* episode_starts,
               const int32_t* actions, int samples, Rng& rng, void* scratch, size_t scratch_bytes,
               PotentialReport* report);

  // Loss and agreement of p on the demonstrations without training (forward only); also usable
  // for an inference P (trainable=false).
  Status evaluate(Network& p, const uint8_t* frames, const uint8_t* episode_starts,
                  const int32_t* actions, int samples, void* scratch, size_t scratch_bytes,
                  float* loss, float* agreement);

  const PotentialTrainingConfig& config() const { return config_; }

 private:
  // Its own blocks (the optimiser plans its state itself), walked by both plan() and bind(), each
  // carved into the member it names.
  void list_blocks(const PotentialTrainingConfig& config, int max_samples, int actions, int history,
                   BlockList& blocks);
  Status check_samples(const Network& p, const uint8_t* frames, const uint8_t* episode_starts,
                       const int32_t* actions, int samples) const;
  // Sample i's K frame pointers into batch_frames_ at row r.
  void gather(const uint8_t* frames, const uint8_t* episode_starts, int i, int r);

  PotentialTrainingConfig config_;
  Optimizer optimizer_;
  int max_samples_ = 0;
  int actions_ = 0;
  int history_ = 1;
  int32_t* order_ = nullptr;                // max_samples
  const uint8_t** batch_frames_ = nullptr;  // batch x history
  float* q_ = nullptr;                      // batch x actions
  float* grad_q_ = nullptr;                 // batch x actions
  bool bound_ = false;
};

}  // namespace rls::models
