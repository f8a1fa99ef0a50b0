// The GEMM shapes the network's fully connected layers run as, beside the layer table they read
// (models/layer_table.h): shared by the network's bookkeeping (network.cc) and its passes
// (network_passes.cc). Internal to models/.
#pragma once

#include "kernels/gemm.h"
#include "models/layer_table.h"

namespace rls::models::layers {

// Y[m x n] = X[m x k] W^T, W stored [n][k] (the fc layout), so the forward pass reads weights
// row by row as they are stored: no transposed copy.
inline kernels::GemmShape fc_forward_shape(int batch, int in, int out) {
  return kernels::GemmShape::nt(batch, out, in);
}

// dW[out x in] = dY^T X: dY is stored [batch][out], hence trans_a.
inline kernels::GemmShape fc_weight_grad_shape(int batch, int in, int out) {
  return kernels::GemmShape::tn(out, in, batch);
}

// dX[batch x in] = dY[batch x out] W[out x in].
inline kernels::GemmShape fc_input_grad_shape(int batch, int in, int out) {
  return kernels::GemmShape::nn(batch, in, out);
}

}  // namespace rls::models::layers
