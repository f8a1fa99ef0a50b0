#include "models/export/int8_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "kernels/direct.h"
#include "kernels/direct_s16.h"
#include "kernels/quantize.h"
#include "models/export/calibration_dots.h"
#include "models/layer_table.h"
#include "models/network.h"
#include "runtime/environment.h"

namespace rls::models {
namespace {

// GPTQ's damping: a fraction of the mean diagonal keeps H invertible when the calibration inputs
// span fewer directions than the layer has columns (25 states against fc1's 3,136 inputs). The
// GPTQ paper uses 1%; on the trained 5x5 agents 0.1% left 15-30% less error in Q.
constexpr double kDampFraction = 0.001;

using models::layers::layer_spec;
using models::layers::LayerSpec;
using sums::dot;
using sums::DotJob;
using sums::dots;

// Pre-activation outputs (no ReLU) of one layer, f32 weights on an f32 input.
Status forward_f32(const LayerSpec& spec, const float* input, const float* w, const float* b,
                   float* out) {
  if (spec.conv) return kernels::f32_conv2d_direct(spec.shape(), input, w, b, false, out);
  return kernels::f32_dense_direct(1, spec.in, spec.out, input, w, b, false, out);
}

// Pre-activation outputs (no ReLU) of one layer with int8 weights on f32 activations ("W8A32",
// kernels/direct.h): conv1 on the frame's bytes, every later layer on f32 inputs. Not the runtime's
// numerics, which quantise each activation tensor to int16 (models/inference_network.cc,
// runtime_q below): calibration models the activations as f32 on purpose, since modelling the
// int16 rounding measured no better (docs/FORMAT.md).
Status forward_w8a32(int layer, const LayerSpec& spec, const uint8_t* frame, const float* input,
                     const CalibratedLayer& l, float* out) {
  if (layer == 0) {
    return kernels::s8_conv2d_direct(spec.shape(), frame, 1.0f / 255.0f, l.values.data(),
                                     l.scales.data(), l.bias.data(), false, out);
  }
  if (spec.conv) {
    return kernels::s8w_conv2d_direct(spec.shape(), input, l.values.data(), l.scales.data(),
                                      l.bias.data(), false, out);
  }
  return kernels::s8w_dense_direct(1, spec.in, spec.out, input, l.values.data(), l.scales.data(),
                                   l.bias.data(), false, out);
}

// Q of one input exactly as the int8 runtime computes it (models/inference_network.cc: int16
// activations quantised per tensor, exact int32 sums, so conv1 in bands there or whole here gives
// the same bits), for the report.
Status runtime_q(const CalibratedLayer* layers, int actions, int history, const uint8_t* input,
                 float* q) {
  constexpr int kWidest = models::layers::kWidestActivation;
  const int in = models::layers::input_count(history);
  std::vector<int16_t> x(static_cast<size_t>(in > kWidest ? in : kWidest));
  std::vector<float> y(static_cast<size_t>(kWidest));
  std::vector<uint64_t> scratch(1024);  // 8 KB: more than any layer's scratch query
  kernels::s16_widen_u8(in, input, x.data());
  float scale = 1.0f / 255.0f;
  for (int layer = 0; layer < models::kLayerCount; ++layer) {
    const LayerSpec spec = layer_spec(layer, actions, history);
    const CalibratedLayer& l = layers[layer];
    const bool last = layer == models::kLayerCount - 1;
    float* out = last ? q : y.data();
    if (spec.conv) {
      RLS_RETURN_IF_ERROR(kernels::s16_conv2d_direct(
          spec.shape(), x.data(), scale, l.values.data(), l.scales.data(), l.bias.data(), true, out,
          scratch.data(), scratch.size() * sizeof(uint64_t)));
    } else {
      RLS_RETURN_IF_ERROR(kernels::s16_dense_direct(
          1, spec.in, spec.out, x.data(), scale, l.values.data(), l.scales.data(), l.bias.data(),
          !last, out, scratch.data(), scratch.size() * sizeof(uint64_t)));
    }
    if (last) break;
    const int next_k = layer_spec(layer + 1, actions, history).cols();
    RLS_RETURN_IF_ERROR(kernels::s16_quantize_dynamic(static_cast<int>(spec.out_count()), y.data(),
                                                      kernels::s16_activation_max(next_k), x.data(),
                                                      &scale));
  }
  return Status::Ok();
}

// The layer input under output position (oy, ox) as a weight row orders it: [kh][kw][in_c] for a
// convolution, the whole input for a dense layer.
void gather_patch(const LayerSpec& spec, const float* input, int oy, int ox, double* patch) {
  if (!spec.conv) {
    for (int i = 0; i < spec.in; ++i)
      patch[i] = input[i];
    return;
  }
  const int run = spec.filters.kernel * spec.filters.in_c;
  for (int ky = 0; ky < spec.filters.kernel; ++ky) {
    const size_t at = (static_cast<size_t>(oy * spec.filters.stride + ky) * spec.filters.in_side +
                       static_cast<size_t>(ox * spec.filters.stride)) *
                      spec.filters.in_c;
    for (int i = 0; i < run; ++i)
      patch[ky * run + i] = input[at + static_cast<size_t>(i)];
  }
}

// For every patch of one frame: h += xq xq^T (upper triangle) and c += xq xf^T, xq being the
// int8 pipeline's input and xf the f32 pipeline's.
void accumulate_statistics(const LayerSpec& spec, const float* int8_input, const float* f32_input,
                           double* h, double* c, std::vector<double>& xq, std::vector<double>& xf) {
  const int n = spec.cols();
  const int side = spec.out_side();
  for (int oy = 0; oy < side; ++oy) {
    for (int ox = 0; ox < side; ++ox) {
      gather_patch(spec, int8_input, oy, ox, xq.data());
      gather_patch(spec, f32_input, oy, ox, xf.data());
      for (int i = 0; i < n; ++i) {
        const double xi = xq[static_cast<size_t>(i)];
        if (xi == 0) continue;  // ReLU outputs are mostly zero: skip their rows
        double* h_row = h + static_cast<size_t>(i) * n;
        for (int j = i; j < n; ++j)
          h_row[j] += xi * xq[static_cast<size_t>(j)];
        double* c_row = c + static_cast<size_t>(i) * n;
        for (int j = 0; j < n; ++j)
          c_row[j] += xi * xf[static_cast<size_t>(j)];
      }
    }
  }
}

// kDampFraction of H's mean diagonal, a zero diagonal entry (an input never seen) counted as 1.
double damping(const std::vector<double>& h, size_t n) {
  double mean_diag = 0;
  for (size_t i = 0; i < n; ++i)
    mean_diag += h[i * n + i] > 0 ? h[i * n + i] : 1.0;
  return kDampFraction * mean_diag / static_cast<double>(n);
}

// a (n x n, lower triangle read) = L L^T; L overwrites that triangle. Row-oriented so that every
// inner product runs over contiguous memory.
Status cholesky_in_place(size_t n, std::vector<double>* a, const char* who) {
  std::vector<double>& m = *a;
  for (size_t j = 0; j < n; ++j) {
    double* mj = &m[j * n];
    const double pivot = mj[j] - dot(mj, mj, static_cast<int>(j));
    if (!(pivot > 0)) {
      return Status::Error(StatusCode::kFailedPrecondition,
                           "%s: matrix not positive definite at %zu", who, j);
    }
    mj[j] = std::sqrt(pivot);
    for (size_t i = j + 1; i < n; i += 4) {
      const int count = static_cast<int>(std::min<size_t>(4, n - i));
      DotJob jobs[4];
      double sums[4];
      for (int d = 0; d < count; ++d)
        jobs[d] = {&m[(i + d) * n], mj, static_cast<int>(j)};
      dots(jobs, count, sums);
      for (int d = 0; d < count; ++d) {
        double* mi = &m[(i + d) * n];
        mi[j] = (mi[j] - sums[d]) / mj[j];
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status gptq_round_rows(int rows, int cols, const float* w, std::vector<double>* h_io, int8_t* q,
                       float* scales) {
  const size_t n = static_cast<size_t>(cols);
  if (rows < 1 || cols < 1 || w == nullptr || h_io == nullptr || h_io->size() != n * n ||
      q == nullptr || scales == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "gptq: rows %d, cols %d (>= 1), a cols x cols Hessian, non-null outputs",
                         rows, cols);
  }
  // The scales are plain rounding's, so the file means the same thing either way.
  RLS_RETURN_IF_ERROR(kernels::s8_quantize_rows(rows, cols, w, q, scales));
  std::vector<double>& h = *h_io;
  for (size_t i = 0; i < n; ++i) {
    // An input that is zero on every calibration frame: any value of its weight is as good.
    if (!(h[i * n + i] > 0)) h[i * n + i] = 1;
  }
  const double damp = damping(h, n);
  // GPTQ needs U, upper triangular with U^T U = H^-1. With R the reversal of the index order and
  // R H R = M M^T (Cholesky, M lower), U = R M^-1 R: one factorisation and one triangular inverse.
  std::vector<double> m(n * n, 0.0);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j <= i; ++j)
      m[i * n + j] = h[(n - 1 - i) * n + (n - 1 - j)] + (i == j ? damp : 0.0);
  RLS_RETURN_IF_ERROR(cholesky_in_place(n, &m, "gptq"));
  // M^-1 into h (H itself is in m now, damped and reversed): forward substitution on each e_j,
  // column j of M^-1 kept contiguous as row j of its transpose. Row i of every column needs only
  // rows before i, so the columns advance together, four of their sums at a time.
  std::fill(h.begin(), h.end(), 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double* mi = &m[i * n];
    h[i * n + i] = 1.0 / mi[i];
    for (size_t j = 0; j < i; j += 4) {
      const int count = static_cast<int>(std::min<size_t>(4, i - j));
      DotJob jobs[4];
      double sums[4];
      for (int d = 0; d < count; ++d)
        jobs[d] = {mi + j + d, &h[(j + d) * n + j + d], static_cast<int>(i - j - d)};
      dots(jobs, count, sums);
      for (int d = 0; d < count; ++d)
        h[(j + d) * n + i] = -sums[d] / mi[i];
    }
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < i; ++j)
      std::swap(h[i * n + j], h[j * n + i]);
  m = std::vector<double>();
  // U[j][k] = M^-1[n-1-j][n-1-k]: turning a row-major matrix by 180 degrees reverses it.
  std::reverse(h.begin(), h.end());
  std::vector<double> row(n);
  for (int r = 0; r < rows; ++r) {
    const float s = scales[r];
    const float* wr = w + static_cast<size_t>(r) * n;
    int8_t* qr = q + static_cast<size_t>(r) * n;
    for (size_t k = 0; k < n; ++k)
      row[k] = wr[k];
    for (size_t j = 0; j < n; ++j) {
      float v = std::nearbyint(static_cast<float>(row[j]) / s);
      v = v > 127.0f ? 127.0f : (v < -127.0f ? -127.0f : v);
      qr[j] = static_cast<int8_t>(v);
      const double* uj = &h[j * n];
      const double err = (row[j] - static_cast<double>(v) * s) / uj[j];
      for (size_t k = j + 1; k < n; ++k)
        row[k] -= err * uj[k];
    }
  }
  return Status::Ok();
}

Status compensate_rows(int rows, int cols, const float* w, const std::vector<double>& h,
                       const std::vector<double>& c, std::vector<float>* out) {
  const size_t n = static_cast<size_t>(cols);
  if (rows < 1 || cols < 1 || w == nullptr || out == nullptr || h.size() != n * n ||
      c.size() != n * n) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "compensation: rows %d, cols %d (>= 1), cols x cols H and C, non-null",
                         rows, cols);
  }
  const double damp = damping(h, n);
  std::vector<double> l(n * n, 0.0);  // Cholesky of H + damp I, lower
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j <= i; ++j)
      l[i * n + j] = h[j * n + i] + (i == j ? damp : 0.0);
  RLS_RETURN_IF_ERROR(cholesky_in_place(n, &l, "compensation"));
  std::vector<double> lt(n * n, 0.0);  // L^T, so that the back substitution reads rows
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j <= i; ++j)
      lt[j * n + i] = l[i * n + j];
  out->resize(static_cast<size_t>(rows) * n);
  // A block of rows at a time, four of their sums in lock-step: the rows' substitutions are
  // independent, and each row of C, L and L^T (n doubles) is read once for the whole block rather
  // than once for every row (C and L are n x n doubles, far larger than the caches).
  constexpr int kBlock = 16;
  std::vector<double> wr(kBlock * n), v(kBlock * n), y(kBlock * n);
  DotJob jobs[4];
  double sums[4];
  for (int r0 = 0; r0 < rows; r0 += kBlock) {
    const int block = std::min(kBlock, rows - r0);
    for (int d = 0; d < block; ++d)
      for (size_t k = 0; k < n; ++k)
        wr[d * n + k] = w[static_cast<size_t>(r0 + d) * n + k];
    for (size_t i = 0; i < n; ++i) {
      for (int d0 = 0; d0 < block; d0 += 4) {
        const int count = std::min(4, block - d0);
        for (int d = 0; d < count; ++d)
          jobs[d] = {&c[i * n], &wr[(d0 + d) * n], cols};
        dots(jobs, count, sums);
        for (int d = 0; d < count; ++d)
          v[(d0 + d) * n + i] = sums[d] + damp * wr[(d0 + d) * n + i];
      }
    }
    for (size_t i = 0; i < n; ++i) {
      for (int d0 = 0; d0 < block; d0 += 4) {
        const int count = std::min(4, block - d0);
        for (int d = 0; d < count; ++d)
          jobs[d] = {&l[i * n], &y[(d0 + d) * n], static_cast<int>(i)};
        dots(jobs, count, sums);
        for (int d = 0; d < count; ++d)
          y[(d0 + d) * n + i] = (v[(d0 + d) * n + i] - sums[d]) / l[i * n + i];
      }
    }
    for (size_t i = n; i-- > 0;) {
      const double* row = &lt[i * n];
      for (int d0 = 0; d0 < block; d0 += 4) {
        const int count = std::min(4, block - d0);
        for (int d = 0; d < count; ++d)
          jobs[d] = {row + i + 1, &y[(d0 + d) * n + i + 1], static_cast<int>(n - i - 1)};
        dots(jobs, count, sums);
        for (int d = 0; d < count; ++d)
          y[(d0 + d) * n + i] = (y[(d0 + d) * n + i] - sums[d]) / row[i];
      }
    }
    for (int d = 0; d < block; ++d)
      for (size_t k = 0; k < n; ++k)
        (*out)[static_cast<size_t>(r0 + d) * n + k] = static_cast<float>(y[d * n + k]);
  }
  return Status::Ok();
}

Status calibrate_int8(const float* parameters, int actions, const uint8_t* frames, int frame_count,
                      CalibratedInt8* out) {
  return calibrate_int8(parameters, actions, 1, frames, frame_count, out);
}

namespace {

// Each input's input to the current layer in the three pipelines: f32, calibrated int8 and plain
// int8 (carried along only to report what calibration gained).
struct Pipelines {
  const uint8_t* inputs = nullptr;
  size_t count = 0;
  size_t in_bytes = 0;
  std::vector<std::vector<float>> f32_in, s8_in, plain_in;
  std::vector<float> f32_out, s8_out, plain_out;
  std::vector<float> f32_q;  // the f32 pipeline's Q, once past the last layer

  const uint8_t* frame(size_t f) const { return inputs + f * in_bytes; }
};

void start_pipelines(const uint8_t* inputs, size_t count, size_t in_bytes, int actions,
                     Pipelines* p) {
  p->inputs = inputs;
  p->count = count;
  p->in_bytes = in_bytes;
  p->f32_in.resize(count);
  p->s8_in.resize(count);
  p->plain_in.resize(count);
  for (size_t f = 0; f < count; ++f) {
    const uint8_t* frame = p->frame(f);
    p->f32_in[f].resize(in_bytes);
    for (size_t i = 0; i < in_bytes; ++i)
      p->f32_in[f][i] = frame[i] / 255.0f;
    p->s8_in[f] = p->f32_in[f];
  }
  p->f32_q.resize(count * static_cast<size_t>(actions));
}

// Plain round-to-nearest int8 of a layer's rows x cols weights and its bias.
Status round_layer_plain(int rows, int cols, const float* w, const float* b,
                         CalibratedLayer* plain) {
  plain->values.resize(static_cast<size_t>(rows) * cols);
  plain->scales.resize(static_cast<size_t>(rows));
  plain->bias.assign(b, b + rows);
  return kernels::s8_quantize_rows(rows, cols, w, plain->values.data(), plain->scales.data());
}

// GPTQ rounding of a layer, from the statistics of its int8 and f32 inputs over every input.
Status round_layer_calibrated(const LayerSpec& spec, const float* w, const float* b,
                              const Pipelines& p, CalibratedLayer* l) {
  const int rows = spec.rows();
  const int cols = spec.cols();
  l->values.resize(static_cast<size_t>(rows) * cols);
  l->scales.resize(static_cast<size_t>(rows));
  l->bias.assign(b, b + rows);
  const size_t nn = static_cast<size_t>(cols) * cols;
  std::vector<double> h(nn, 0.0), c(nn, 0.0);
  std::vector<double> xq(static_cast<size_t>(cols)), xf(static_cast<size_t>(cols));
  for (size_t f = 0; f < p.count; ++f)
    accumulate_statistics(spec, p.s8_in[f].data(), p.f32_in[f].data(), h.data(), c.data(), xq, xf);
  std::vector<float> compensated;
  RLS_RETURN_IF_ERROR(compensate_rows(rows, cols, w, h, c, &compensated));
  c = std::vector<double>();
  return gptq_round_rows(rows, cols, compensated.data(), &h, l->values.data(), l->scales.data());
}

// Bias correction: the mean error per output channel, over inputs and output positions.
Status correct_bias(int layer, const LayerSpec& spec, const float* w, const float* b, Pipelines& p,
                    CalibratedLayer* l) {
  const int rows = spec.rows();
  const size_t outs = spec.out_count();
  std::vector<double> error_sum(static_cast<size_t>(rows), 0.0);
  p.f32_out.resize(outs);
  p.s8_out.resize(outs);
  p.plain_out.resize(outs);
  for (size_t f = 0; f < p.count; ++f) {
    RLS_RETURN_IF_ERROR(forward_f32(spec, p.f32_in[f].data(), w, b, p.f32_out.data()));
    RLS_RETURN_IF_ERROR(
        forward_w8a32(layer, spec, p.frame(f), p.s8_in[f].data(), *l, p.s8_out.data()));
    for (size_t i = 0; i < outs; ++i)
      error_sum[i % static_cast<size_t>(rows)] += static_cast<double>(p.f32_out[i]) - p.s8_out[i];
  }
  const double per_channel = static_cast<double>(outs / static_cast<size_t>(rows)) * p.count;
  for (int r = 0; r < rows; ++r)
    l->bias[static_cast<size_t>(r)] +=
        static_cast<float>(error_sum[static_cast<size_t>(r)] / per_channel);
  return Status::Ok();
}

// The next layer's inputs in all three pipelines (after ReLU), or, after the last layer, the f32
// pipeline's Q.
Status advance_pipelines(int layer, const LayerSpec& spec, const float* w, const float* b,
                         const CalibratedLayer& l, const CalibratedLayer& plain, Pipelines& p) {
  const size_t outs = spec.out_count();
  const bool last = layer == models::kLayerCount - 1;
  for (size_t f = 0; f < p.count; ++f) {
    const uint8_t* frame = p.frame(f);
    RLS_RETURN_IF_ERROR(forward_f32(spec, p.f32_in[f].data(), w, b, p.f32_out.data()));
    RLS_RETURN_IF_ERROR(forward_w8a32(layer, spec, frame, p.s8_in[f].data(), l, p.s8_out.data()));
    RLS_RETURN_IF_ERROR(
        forward_w8a32(layer, spec, frame, p.plain_in[f].data(), plain, p.plain_out.data()));
    if (last) {
      std::copy(p.f32_out.begin(), p.f32_out.end(), p.f32_q.begin() + f * outs);
      continue;
    }
    for (size_t i = 0; i < outs; ++i) {
      p.f32_out[i] = std::max(p.f32_out[i], 0.0f);
      p.s8_out[i] = std::max(p.s8_out[i], 0.0f);
      p.plain_out[i] = std::max(p.plain_out[i], 0.0f);
    }
    p.f32_in[f] = p.f32_out;
    p.s8_in[f] = p.s8_out;
    p.plain_in[f] = p.plain_out;
  }
  return Status::Ok();
}

// The report: the runtime's own Q with both roundings against the f32 pipeline's.
Status report_q_errors(const CalibratedLayer* plains, int actions, int history, const Pipelines& p,
                       CalibratedInt8* out) {
  double max_plain = 0, max_calibrated = 0;
  std::vector<float> q(static_cast<size_t>(actions));
  for (size_t f = 0; f < p.count; ++f) {
    const uint8_t* frame = p.frame(f);
    const float* want = p.f32_q.data() + f * static_cast<size_t>(actions);
    RLS_RETURN_IF_ERROR(runtime_q(out->layers, actions, history, frame, q.data()));
    for (int a = 0; a < actions; ++a)
      max_calibrated = std::max(max_calibrated, std::fabs(double{q[a]} - want[a]));
    RLS_RETURN_IF_ERROR(runtime_q(plains, actions, history, frame, q.data()));
    for (int a = 0; a < actions; ++a)
      max_plain = std::max(max_plain, std::fabs(double{q[a]} - want[a]));
  }
  out->report.max_q_error_plain = max_plain;
  out->report.max_q_error_calibrated = max_calibrated;
  return Status::Ok();
}

}  // namespace

Status calibrate_int8(const float* parameters, int actions, int history, const uint8_t* inputs,
                      int input_count, CalibratedInt8* out) {
  if (parameters == nullptr || inputs == nullptr || out == nullptr || input_count < 1 ||
      actions < 1 || history < 1 || history > models::layers::kMaxHistory) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibrate: %d inputs and %d actions (both >= 1), history %d (1..%d), "
                         "non-null pointers",
                         input_count, actions, history, models::layers::kMaxHistory);
  }
  Pipelines pipelines;
  start_pipelines(inputs, static_cast<size_t>(input_count),
                  static_cast<size_t>(models::layers::input_count(history)), actions, &pipelines);
  CalibratedLayer plains[models::kLayerCount];
  for (int layer = 0; layer < models::kLayerCount; ++layer) {
    const LayerSpec spec = layer_spec(layer, actions, history);
    const models::ParameterTensor wt = models::Network::tensor(actions, history, 2 * layer);
    const models::ParameterTensor bt = models::Network::tensor(actions, history, 2 * layer + 1);
    const float* w = parameters + wt.offset;
    const float* b = parameters + bt.offset;
    RLS_RETURN_IF_ERROR(round_layer_plain(spec.rows(), spec.cols(), w, b, &plains[layer]));
    CalibratedLayer& l = out->layers[layer];
    RLS_RETURN_IF_ERROR(round_layer_calibrated(spec, w, b, pipelines, &l));
    RLS_RETURN_IF_ERROR(correct_bias(layer, spec, w, b, pipelines, &l));
    RLS_RETURN_IF_ERROR(advance_pipelines(layer, spec, w, b, l, plains[layer], pipelines));
  }
  RLS_RETURN_IF_ERROR(report_q_errors(plains, actions, history, pipelines, out));
  out->history = history;
  out->report.frames = input_count;
  return Status::Ok();
}

}  // namespace rls::models
