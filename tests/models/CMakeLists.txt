# Network, optimisers and P (network_test.cc, optimizer_test.cc, potential_trainer_test.cc).
rls_add_test(models_network_tests LABEL models
  SOURCES network_test.cc optimizer_test.cc potential_trainer_test.cc
  LIBS rls_models rls_env rls_host)
# Replay, agent (and its frame history), checkpoints and the training loop; every planned
# object's bind against its plan.
rls_add_test(models_agent_tests LABEL models TIMEOUT 900
  SOURCES replay_test.cc agent_test.cc history_test.cc checkpoint_test.cc bind_matches_plan_test.cc
  LIBS rls_models rls_env rls_host)
# Actor-critic: its arithmetic against references, the A2C learner's plan, heap, threads and
# shaped rewards.
rls_add_test(models_actor_critic_tests LABEL models
  SOURCES actor_critic_loss_test.cc a2c_test.cc a3c_test.cc
  LIBS rls_a3c rls_models rls_env rls_host)
# Its naive A3C reference must round as the libraries do (no FMA contraction, RlsWarnings.cmake):
# on aarch64 the compiler would otherwise fuse gamma P(s') - P(s) into one rounding.
target_compile_options(models_actor_critic_tests PRIVATE -ffp-contract=off)
# The phased plans of DQN and A2C: P's training blocks overlaid on the learning's, and runs on
# that layout bit-identical to the layout without overlay, fresh and resumed.
rls_add_test(models_phased_plan_tests LABEL models
  SOURCES phased_plan_test.cc
  LIBS rls_models rls_env rls_host)
# The long runs: the bounded learning run (about a minute in the release build) and P trained on
# 30x30; label slow so emulated and sanitizer runs may leave them out.
rls_add_test(models_learning_tests WHOLE LABEL models slow TIMEOUT 900
  SOURCES learning_test.cc potential_trainer_30x30_test.cc
  LIBS rls_models rls_env)
# The second task: shaped DQN on the example maze (env/maze.h) within 10 epochs of 1,000 steps,
# P trained from the teacher's pairs recorded to .npy files (rls_host's demonstration folders);
# under a minute on one core in the release build, labelled as the grid's learning run.
rls_add_test(models_maze_learning_tests WHOLE LABEL models slow TIMEOUT 900
  SOURCES maze_learning_test.cc
  LIBS rls_models rls_env rls_host)
# The first-person maze from recorded demonstrations: shaped DQN on the 3x3-cell rooms maze.
rls_add_test(models_first_person_learning_tests WHOLE LABEL models slow TIMEOUT 1800
  SOURCES first_person_learning_test.cc
  LIBS rls_models rls_env rls_host)
# Inference from rlsw weight files (f32 and int8), the path firmware runs.
if(TARGET rls_tools_common)
  rls_add_test(models_inference_tests LABEL models SOURCES inference_network_test.cc
    LIBS rls_tools_common rls_models rls_env)
  # Its W8A16 reference must round as the libraries do (no FMA contraction, RlsWarnings.cmake).
  target_compile_options(models_inference_tests PRIVATE -ffp-contract=off)
endif()
