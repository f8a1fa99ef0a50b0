add_library(rls_models STATIC
  network.cc
  optimizer.cc
  potential_trainer.cc
  replay.cc
  agent.cc
  protocol.cc
  checkpoint.cc
)
target_link_libraries(rls_models PUBLIC rls_kernels rls_runtime)
rls_embedded_library(rls_models)
