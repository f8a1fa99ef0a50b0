# models/export/: writing a trained network as a weight file, the export step after training. The
# rlsw and safetensors writers (rlsw_writer.h; the reader is runtime/weight_file.h) and the
# calibrated int8 rounding (int8_calibration.h). Host only: both build their results in vectors,
# once per export, never inside training or inference. Library rules otherwise: no exceptions, no
# RTTI, Status. Not installed with the package (cmake/RlsInstall.cmake).
add_library(rls_export STATIC rlsw_writer.cc int8_calibration.cc)
target_link_libraries(rls_export PUBLIC rls_models rls_kernels rls_runtime)
rls_embedded_library(rls_export)
