// Writers of a network's parameters (rlshape's contiguous block, models/network.h) as an rlsw file
// (docs/FORMAT.md, read by runtime/weight_file.h) or as safetensors for PyTorch. Host code, the
// export step after training (rls_export, never in firmware): they build the whole file in a
// vector, which the caller writes atomically. They need the network's layout and the int8 kernels,
// so they live in models/ rather than beside the reader in runtime/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "models/export/int8_calibration.h"
#include "runtime/status.h"
#include "runtime/weight_file.h"

namespace rls::models {

// One tensor for the generic writer: real values in rlshape's layout, quantised to int8 per row
// of shape[0] when `quantise` and the file is int8 -- by plain rounding (kernels/quantize.h), or
// taken as given from `values` and `scales` when those are set (calibrated rounding).
struct RlswTensorInput {
  const char* name;
  int rank;
  int64_t shape[kWeightMaxRank];
  const float* data;
  bool quantise;
  const int8_t* values = nullptr;  // [shape[0] x rest], each in -127..127
  const float* scales = nullptr;   // [shape[0]], finite and > 0
};

// Any table (tests build small files with it); build_rlsw is this with the DQN's table.
// `history` (1..kWeightMaxHistory) goes into the header, as 0 for 1 (docs/FORMAT.md); the
// overload without it writes 1.
Status build_rlsw_tensors(WeightArch arch, WeightDtype dtype, int actions, int history,
                          const RlswTensorInput* tensors, int count, std::vector<uint8_t>* out);
Status build_rlsw_tensors(WeightArch arch, WeightDtype dtype, int actions,
                          const RlswTensorInput* tensors, int count, std::vector<uint8_t>* out);

// rlsw, f32 or int8 (weights quantised per output channel, biases f32), of a network of
// `history` input frames (models/network.h's layout for that history); without it, one frame.
Status build_rlsw(const float* parameters, int actions, int history, WeightDtype dtype,
                  std::vector<uint8_t>* out);
Status build_rlsw(const float* parameters, int actions, WeightDtype dtype,
                  std::vector<uint8_t>* out);

// int8 rlsw from calibrated integers, scales and biases (models/export/int8_calibration.h), of the
// history they were calibrated for.
Status build_rlsw_calibrated(const float* parameters, int actions, const CalibratedInt8& calibrated,
                             std::vector<uint8_t>* out);

// safetensors with PyTorch's names and layouts: conv weights OIHW (conv1.weight [32][K][8][8]),
// fc1.weight's columns in C,H,W order, "F32" little-endian. `metadata` pairs go into
// "__metadata__"; the caller adds the history there (the exporter does for K > 1).
Status build_safetensors(const float* parameters, int actions, int history,
                         const std::vector<std::pair<std::string, std::string>>& metadata,
                         std::vector<uint8_t>* out);
Status build_safetensors(const float* parameters, int actions,
                         const std::vector<std::pair<std::string, std::string>>& metadata,
                         std::vector<uint8_t>* out);

// A C/C++ source (or, for a path ending in .S/.s, an assembler file using .incbin of
// `incbin_path`) that defines `symbol` (64-byte aligned, const, so it lands in flash) and
// `symbol`_size.
std::string emit_c_source(const std::vector<uint8_t>& bytes, const std::string& symbol);
std::string emit_asm_source(const std::string& incbin_path, const std::string& symbol);

}  // namespace rls::models
