// The phases of a training run, for plans whose blocks overlap by phase (runtime/plan.h): P is
// trained on the demonstrations at startup, before the learner's first step; then the learning,
// in which the agent acts (the actors' steps, P on their states, test sessions) and updates (the
// learner's forward and backward over its batch, the optimiser's step). A block of P's training
// (its gradients, its optimiser's state, the demonstrations) shares bytes with blocks of the
// learning whose contents are written after P is trained, before they are read.
#pragma once

#include <cstdint>

#include "models/network.h"
#include "runtime/plan.h"

namespace rls::models::run_phases {

constexpr uint32_t kPotentialTraining = 1u << 0;
constexpr uint32_t kActing = 1u << 1;
constexpr uint32_t kUpdate = 1u << 2;
constexpr uint32_t kLearning = kActing | kUpdate;

// Names the phases in `plan` in the order that gives them the bits above; call it on a plan of
// one's own before its first block.
inline void name_phases(Plan& plan) {
  plan.phase("p_training");
  plan.phase("acting");
  plan.phase("update");
}

// The trained network of the learning (DQN's Q, the actor-critic): its parameters live in every
// phase, its gradients and backward scratch in the updates, its activations whenever it runs
// forward.
inline NetworkPhases learner_network_phases() {
  NetworkPhases phases;
  phases.parameters = Plan::kAllPhases;
  phases.gradients = kUpdate;
  phases.activations = kLearning;
  phases.backward = kUpdate;
  return phases;
}

// The potential network P: it learns at startup only, so its gradients and backward scratch live
// in P's training; it runs forward then and on the acting states (each new frame, the actors'
// states).
inline NetworkPhases potential_network_phases() {
  NetworkPhases phases;
  phases.parameters = Plan::kAllPhases;
  phases.gradients = kPotentialTraining;
  phases.activations = kPotentialTraining | kActing;
  phases.backward = kPotentialTraining;
  return phases;
}

}  // namespace rls::models::run_phases
