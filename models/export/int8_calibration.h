// Calibrated int8 export of the DQN: the same file format and runtime numerics as plain rounding
// (docs/FORMAT.md: per-row int8 weights, f32 biases; the runtime quantises activations to int16),
// but the integers and the biases are chosen with calibration frames so that the int8 network's
// outputs on them stay close to the f32 network's.
//
// Layer by layer, in forward order, each layer sees the inputs an int8-weight pipeline gives it
// (the earlier layers already quantised), with f32 activations (kernels/direct.h's W8A32
// kernels; modelling the runtime's int16 activations instead measured no better):
//   1. Compensation: real weights W' that map those inputs Xq onto what the f32 layer makes of the
//      f32 network's inputs Xf (least squares, damped towards W), so that a layer undoes on the
//      calibration states what rounding the earlier layers did.
//   2. Weights: error-compensating rounding of W' (GPTQ, Frantar et al. 2022). Columns are rounded
//      one by one; each rounding error is spread over the row's not-yet-rounded columns along the
//      inverse of H = Xq^T Xq + damping, which minimises the layer's output error on the
//      calibration inputs rather than each weight's own error. The per-row scales are plain
//      rounding's (max |w'| / 127), so nothing in the file changes meaning.
//   3. Bias correction: each output channel's mean error over the calibration inputs (int8 layer
//      on int8-pipeline inputs against the f32 layer on f32-pipeline inputs) is subtracted from the
//      f32 bias, which removes the systematic shift the earlier layers' errors leave.
// Host code, the export step after training (rls_export: vectors, doubles); the firmware only ever
// sees the resulting file.
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/status.h"

namespace rls::models {

struct CalibratedLayer {
  std::vector<int8_t> values;  // [rows x cols], rlshape's layout
  std::vector<float> scales;   // [rows]
  std::vector<float> bias;     // [rows], corrected
};

struct CalibrationReport {
  int frames = 0;  // calibration inputs (stacks of `history` frames)
  // Over the calibration frames, the largest |Q_int8 - Q_f32| with plain rounding and after
  // calibration (the runtime's own int8 kernels compute both).
  double max_q_error_plain = 0;
  double max_q_error_calibrated = 0;
};

struct CalibratedInt8 {
  CalibratedLayer layers[5];  // conv1, conv2, conv3, fc1, out
  int history = 1;            // frames per input: conv1's input channels
  CalibrationReport report;
};

// `parameters` in rlshape's layout (models/network.h) for `actions` outputs and `history` input
// frames; `inputs` holds input_count inputs of layers::input_count(history) bytes each, the K
// frames of one input interleaved as conv1 reads them (NHWC, C = K, oldest first): the stacks the
// network will be asked about. At K = 1 an input is one observation.
Status calibrate_int8(const float* parameters, int actions, int history, const uint8_t* inputs,
                      int input_count, CalibratedInt8* out);
// One frame per input (history 1).
Status calibrate_int8(const float* parameters, int actions, const uint8_t* frames, int frame_count,
                      CalibratedInt8* out);

// Step 1 alone, exposed for tests: with H = sum xq xq^T (upper triangle read) and
// C = sum xq xf^T over the calibration inputs (both [cols x cols]), each row of *out is
//   w'_r = argmin sum (xf . w_r - xq . w'_r)^2 + damp |w'_r - w_r|^2
//        = (H + damp I)^-1 (C + damp I) w_r,
// damp being GPTQ's damping of H.
Status compensate_rows(int rows, int cols, const float* w, const std::vector<double>& h,
                       const std::vector<double>& c, std::vector<float>* out);

// The rounding of step 2 alone, exposed for tests: rounds the [rows x cols] matrix w with the
// Hessian h ([cols x cols], symmetric; only its upper triangle is read; overwritten) into q and
// scales (scales as plain rounding).
Status gptq_round_rows(int rows, int cols, const float* w, std::vector<double>* h, int8_t* q,
                       float* scales);

}  // namespace rls::models
