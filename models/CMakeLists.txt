add_library(rls_models STATIC
  network.cc
  network_passes.cc
  optimizer.cc
  potential_trainer.cc
  replay.cc
  agent.cc
  protocol.cc
  checkpoint.cc
  replay_references.cc
  inference_network.cc
  actor_critic_loss.cc
  a2c.cc
  a2c_protocol.cc
  a2c_checkpoint.cc
)
target_link_libraries(rls_models PUBLIC rls_kernels rls_runtime)
rls_embedded_library(rls_models)
# Nothing reads errno after maths; without it GCC will not vectorise std::sqrt in the optimisers.
target_compile_options(rls_models PRIVATE -fno-math-errno)

if(NOT RLS_FIRMWARE)
  # A3C's learners are threads (std::thread, std::mutex): host only, beside the worker pool.
  add_library(rls_a3c STATIC a3c.cc a3c_run.cc a3c_protocol.cc a3c_checkpoint.cc)
  target_link_libraries(rls_a3c PUBLIC rls_models rls_host)
  rls_embedded_library(rls_a3c)
  target_compile_options(rls_a3c PRIVATE -fno-math-errno)
endif()

if(NOT RLS_FIRMWARE)
  # Writing weight files at export time (rls_export): models/export/.
  add_subdirectory(export)
endif()
