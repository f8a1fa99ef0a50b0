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
  kernels::GemmShape shape;
  shape.m = batch;
  shape.n = out;
  shape.k = in;
  shape.trans_b = true;
  shape.lda = in;
  shape.ldb = in;
  shape.ldc = out;
  return shape;
}

// dW[out x in] = dY^T X: dY is stored [batch][out], hence trans_a.
inline kernels::GemmShape fc_weight_grad_shape(int batch, int in, int out) {
  kernels::GemmShape shape;
  shape.m = out;
  shape.n = in;
  shape.k = batch;
  shape.trans_a = true;
  shape.lda = out;
  shape.ldb = in;
  shape.ldc = in;
  return shape;
}

// dX[batch x in] = dY[batch x out] W[out x in].
inline kernels::GemmShape fc_input_grad_shape(int batch, int in, int out) {
  kernels::GemmShape shape;
  shape.m = batch;
  shape.n = in;
  shape.k = out;
  shape.lda = out;
  shape.ldb = in;
  shape.ldc = in;
  return shape;
}

}  // namespace rls::models::layers
