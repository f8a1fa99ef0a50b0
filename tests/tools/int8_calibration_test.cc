// Calibrated int8 export (models/export/int8_calibration.h): GPTQ rounding against plain rounding
// on hand-checkable cases, and the whole calibration on a network, checked with the runtime's
// InferenceNetwork (the numbers the exporter reports are the ones a controller will compute), on
// one frame and on the stacks of K = 2 frames (tools/common/task_stacks.h).
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "env/grid_nav.h"
#include "kernels/quantize.h"
#include "models/export/calibration_dots.h"
#include "models/export/int8_calibration.h"
#include "models/export/rlsw_writer.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/rng.h"
#include "tools/common/task_stacks.h"

namespace rls::tools {
namespace {

std::vector<float> random_matrix(Rng& rng, size_t count, float lo, float hi) {
  std::vector<float> v(count);
  for (auto& x : v)
    x = lo + (hi - lo) * rng.uniform_float();
  return v;
}

// With a diagonal Hessian no column's error says anything about another's: GPTQ spreads nothing
// and must give plain rounding, bit for bit.
TEST(Gptq, DiagonalHessianGivesPlainRounding) {
  Rng rng(3, 1);
  const int rows = 7, cols = 40;
  const std::vector<float> w = random_matrix(rng, static_cast<size_t>(rows) * cols, -2, 2);
  std::vector<double> h(static_cast<size_t>(cols) * cols, 0.0);
  for (int i = 0; i < cols; ++i)
    h[static_cast<size_t>(i) * cols + i] = 0.1 + rng.uniform_float();
  std::vector<int8_t> q(w.size()), plain(w.size());
  std::vector<float> scales(rows), plain_scales(rows);
  ASSERT_TRUE(models::gptq_round_rows(rows, cols, w.data(), &h, q.data(), scales.data()).ok());
  ASSERT_TRUE(
      kernels::s8_quantize_rows(rows, cols, w.data(), plain.data(), plain_scales.data()).ok());
  EXPECT_EQ(q, plain);
  EXPECT_EQ(scales, plain_scales);
}

// Correlated inputs (x = A z, z of lower dimension): GPTQ's output error on them, ||(W - Q) X||,
// must be well below plain rounding's, with the same scales and the values in -127..127.
TEST(Gptq, LowersTheOutputErrorOnCorrelatedInputs) {
  Rng rng(5, 1);
  const int rows = 16, cols = 96, latent = 12, samples = 400;
  const std::vector<float> w = random_matrix(rng, static_cast<size_t>(rows) * cols, -1, 1);
  const std::vector<float> a = random_matrix(rng, static_cast<size_t>(cols) * latent, -1, 1);
  std::vector<double> x(static_cast<size_t>(samples) * cols);
  for (int s = 0; s < samples; ++s) {
    std::vector<float> z = random_matrix(rng, latent, -1, 1);
    for (int c = 0; c < cols; ++c) {
      double v = 0;
      for (int l = 0; l < latent; ++l)
        v += double{a[static_cast<size_t>(c) * latent + l]} * z[static_cast<size_t>(l)];
      x[static_cast<size_t>(s) * cols + c] = v;
    }
  }
  std::vector<double> h(static_cast<size_t>(cols) * cols, 0.0);
  for (int s = 0; s < samples; ++s)
    for (int i = 0; i < cols; ++i)
      for (int j = 0; j < cols; ++j)
        h[static_cast<size_t>(i) * cols + j] +=
            x[static_cast<size_t>(s) * cols + i] * x[static_cast<size_t>(s) * cols + j];
  std::vector<int8_t> q(w.size()), plain(w.size());
  std::vector<float> scales(rows), plain_scales(rows);
  ASSERT_TRUE(models::gptq_round_rows(rows, cols, w.data(), &h, q.data(), scales.data()).ok());
  ASSERT_TRUE(
      kernels::s8_quantize_rows(rows, cols, w.data(), plain.data(), plain_scales.data()).ok());
  EXPECT_EQ(scales, plain_scales);
  auto output_error = [&](const std::vector<int8_t>& values) {
    double sum = 0;
    for (int s = 0; s < samples; ++s)
      for (int r = 0; r < rows; ++r) {
        double e = 0;
        for (int c = 0; c < cols; ++c) {
          const size_t k = static_cast<size_t>(r) * cols + c;
          e += (double{w[k]} - double{scales[static_cast<size_t>(r)]} * values[k]) *
               x[static_cast<size_t>(s) * cols + c];
        }
        sum += e * e;
      }
    return sum;
  };
  const double gptq = output_error(q), nearest = output_error(plain);
  EXPECT_LT(gptq, 0.25 * nearest) << gptq << " vs " << nearest;
  for (int8_t v : q)
    EXPECT_GE(v, -127);
}

// Statistics of sample rows xq (int8-pipeline inputs) and xf (f32-pipeline inputs).
void statistics(const std::vector<double>& xq, const std::vector<double>& xf, int samples, int cols,
                std::vector<double>* h, std::vector<double>* c) {
  h->assign(static_cast<size_t>(cols) * cols, 0.0);
  c->assign(static_cast<size_t>(cols) * cols, 0.0);
  for (int s = 0; s < samples; ++s)
    for (int i = 0; i < cols; ++i)
      for (int j = 0; j < cols; ++j) {
        const size_t at = static_cast<size_t>(s) * cols;
        (*h)[static_cast<size_t>(i) * cols + j] += xq[at + i] * xq[at + j];
        (*c)[static_cast<size_t>(i) * cols + j] += xq[at + i] * xf[at + j];
      }
}

// When both pipelines see the same inputs there is nothing to undo: W' = W.
TEST(Compensation, SameInputsKeepTheWeights) {
  Rng rng(7, 1);
  const int rows = 5, cols = 30, samples = 12;  // fewer samples than columns: H is singular
  const std::vector<float> w = random_matrix(rng, static_cast<size_t>(rows) * cols, -1, 1);
  std::vector<double> x(static_cast<size_t>(samples) * cols);
  for (auto& v : x)
    v = rng.uniform_float();
  std::vector<double> h, c;
  statistics(x, x, samples, cols, &h, &c);
  std::vector<float> out;
  ASSERT_TRUE(models::compensate_rows(rows, cols, w.data(), h, c, &out).ok());
  ASSERT_EQ(out.size(), w.size());
  for (size_t k = 0; k < w.size(); ++k)
    EXPECT_NEAR(out[k], w[k], 1e-5) << k;
}

// Inputs distorted by a fixed linear map (an earlier layer's systematic error): W' on xq gives
// back W on xf, up to the damping, where W itself is far off.
TEST(Compensation, UndoesAnInputErrorOnTheCalibrationInputs) {
  Rng rng(9, 1);
  const int rows = 6, cols = 24, samples = 200;
  const std::vector<float> w = random_matrix(rng, static_cast<size_t>(rows) * cols, -1, 1);
  std::vector<double> xf(static_cast<size_t>(samples) * cols), xq(xf.size());
  std::vector<double> distortion(static_cast<size_t>(cols) * cols);  // I + small cross-talk
  for (int i = 0; i < cols; ++i)
    for (int j = 0; j < cols; ++j)
      distortion[static_cast<size_t>(i) * cols + j] =
          (i == j ? 1.0 : 0.0) + 0.05 * (rng.uniform_float() - 0.5);
  for (int sample = 0; sample < samples; ++sample) {
    const size_t at = static_cast<size_t>(sample) * cols;
    for (int i = 0; i < cols; ++i)
      xf[at + i] = rng.uniform_float();
    for (int i = 0; i < cols; ++i) {
      double v = 0;
      for (int j = 0; j < cols; ++j)
        v += distortion[static_cast<size_t>(i) * cols + j] * xf[at + j];
      xq[at + i] = v;
    }
  }
  std::vector<double> h, c;
  statistics(xq, xf, samples, cols, &h, &c);
  std::vector<float> out;
  ASSERT_TRUE(models::compensate_rows(rows, cols, w.data(), h, c, &out).ok());
  auto error = [&](const std::vector<float>& weights) {
    double sum = 0;
    for (int s = 0; s < samples; ++s)
      for (int r = 0; r < rows; ++r) {
        double e = 0;
        for (int i = 0; i < cols; ++i) {
          const size_t at = static_cast<size_t>(s) * cols + i;
          e += double{w[static_cast<size_t>(r) * cols + i]} * xf[at] -
               double{weights[static_cast<size_t>(r) * cols + i]} * xq[at];
        }
        sum += e * e;
      }
    return sum;
  };
  EXPECT_LT(error(out), 0.01 * error(w)) << error(out) << " vs " << error(w);
  EXPECT_FALSE(models::compensate_rows(rows, cols + 1, w.data(), h, c, &out).ok());
}

// The plain computation the calibration's interleaved sums must reproduce bit for bit: one dot
// product at a time (four partial sums over k mod 4, the tail into the first), Cholesky row by
// row, M^-1 column by column, each row's substitutions alone.
double plain_dot(const double* a, const double* b, size_t n) {
  double s[4] = {0, 0, 0, 0};
  size_t k = 0;
  for (; k + 4 <= n; k += 4)
    for (size_t lane = 0; lane < 4; ++lane)
      s[lane] += a[k + lane] * b[k + lane];
  for (; k < n; ++k)
    s[0] += a[k] * b[k];
  return (s[0] + s[1]) + (s[2] + s[3]);
}

void plain_cholesky(size_t n, std::vector<double>& m) {
  for (size_t j = 0; j < n; ++j) {
    m[j * n + j] = std::sqrt(m[j * n + j] - plain_dot(&m[j * n], &m[j * n], j));
    for (size_t i = j + 1; i < n; ++i)
      m[i * n + j] = (m[i * n + j] - plain_dot(&m[i * n], &m[j * n], j)) / m[j * n + j];
  }
}

double plain_damping(const std::vector<double>& h, size_t n) {
  double mean = 0;
  for (size_t i = 0; i < n; ++i)
    mean += h[i * n + i] > 0 ? h[i * n + i] : 1.0;
  return 0.001 * mean / static_cast<double>(n);
}

std::vector<float> plain_compensation(int rows, size_t n, const std::vector<float>& w,
                                      const std::vector<double>& h, const std::vector<double>& c) {
  const double damp = plain_damping(h, n);
  std::vector<double> l(n * n, 0.0);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j <= i; ++j)
      l[i * n + j] = h[j * n + i] + (i == j ? damp : 0.0);
  plain_cholesky(n, l);
  std::vector<float> out(static_cast<size_t>(rows) * n);
  for (int r = 0; r < rows; ++r) {
    std::vector<double> wr(w.begin() + static_cast<long>(r * n),
                           w.begin() + static_cast<long>((r + 1) * n));
    std::vector<double> y(n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      const double v = plain_dot(&c[i * n], wr.data(), n) + damp * wr[i];
      y[i] = (v - plain_dot(&l[i * n], y.data(), i)) / l[i * n + i];
    }
    for (size_t i = n; i-- > 0;) {
      double sum = 0;  // row i of L^T past the diagonal is column i of L below it
      std::vector<double> lt_row(n - i - 1);
      for (size_t k = i + 1; k < n; ++k)
        lt_row[k - i - 1] = l[k * n + i];
      sum = plain_dot(lt_row.data(), &y[i + 1], n - i - 1);
      y[i] = (y[i] - sum) / l[i * n + i];
    }
    for (size_t k = 0; k < n; ++k)
      out[static_cast<size_t>(r) * n + k] = static_cast<float>(y[k]);
  }
  return out;
}

std::vector<int8_t> plain_gptq(int rows, size_t n, const std::vector<float>& w,
                               std::vector<double> h, const std::vector<float>& scales) {
  for (size_t i = 0; i < n; ++i)
    if (!(h[i * n + i] > 0)) h[i * n + i] = 1;
  const double damp = plain_damping(h, n);
  std::vector<double> m(n * n, 0.0);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j <= i; ++j)
      m[i * n + j] = h[(n - 1 - i) * n + (n - 1 - j)] + (i == j ? damp : 0.0);
  plain_cholesky(n, m);
  std::vector<double> inverse(n * n, 0.0);  // M^-1, lower, column by column
  for (size_t j = 0; j < n; ++j) {
    std::vector<double> x(n, 0.0);
    x[j] = 1.0 / m[j * n + j];
    for (size_t i = j + 1; i < n; ++i)
      x[i] = -plain_dot(&m[i * n + j], &x[j], i - j) / m[i * n + i];
    for (size_t i = j; i < n; ++i)
      inverse[i * n + j] = x[i];
  }
  std::vector<int8_t> q(static_cast<size_t>(rows) * n);
  for (int r = 0; r < rows; ++r) {
    std::vector<double> row(w.begin() + static_cast<long>(r * n),
                            w.begin() + static_cast<long>((r + 1) * n));
    for (size_t j = 0; j < n; ++j) {
      const float s = scales[static_cast<size_t>(r)];
      float v = std::nearbyint(static_cast<float>(row[j]) / s);
      v = v > 127.0f ? 127.0f : (v < -127.0f ? -127.0f : v);
      q[static_cast<size_t>(r) * n + j] = static_cast<int8_t>(v);
      // U[j][k] = M^-1[n-1-j][n-1-k]
      const double ujj = inverse[(n - 1 - j) * n + (n - 1 - j)];
      const double err = (row[j] - static_cast<double>(v) * s) / ujj;
      for (size_t k = j + 1; k < n; ++k)
        row[k] -= err * inverse[(n - 1 - j) * n + (n - 1 - k)];
    }
  }
  return q;
}

// Four sums in lock-step, of different lengths and offsets (every remainder mod 4, lengths 0 and
// 1, vectors at odd addresses), are each the one-at-a-time sum, bit for bit.
TEST(Calibration, LockStepDotsAreTheOneAtATimeSums) {
  Rng rng(23, 1);
  std::vector<double> a(400), b(400);
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = 2.0 * rng.uniform_float() - 1.0 + 1e-9 * rng.uniform_float();
    b[i] = 2.0 * rng.uniform_float() - 1.0;
  }
  int checked = 0;
  for (int count = 1; count <= 4; ++count) {
    for (int trial = 0; trial < 200; ++trial) {
      models::sums::DotJob jobs[4];
      for (int d = 0; d < count; ++d) {
        const int n = static_cast<int>(rng.uniform_float() * 70.0f) + (trial < 4 ? trial - 3 : 0);
        const size_t at = static_cast<size_t>(rng.uniform_float() * 300.0f);
        jobs[d] = {&a[at], &b[at / 2 + static_cast<size_t>(d)], n < 0 ? 0 : n};
      }
      double out[4];
      models::sums::dots(jobs, count, out);
      for (int d = 0; d < count; ++d) {
        ASSERT_EQ(out[d], models::sums::dot(jobs[d].a, jobs[d].b, jobs[d].n)) << count << " " << d;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 2000);
}

// The calibration sums several dot products in lock-step and blocks its rows; each sum is still
// the plain one's, so rounding and compensation give the plain computation's bits, on sizes that
// leave every remainder (rows and columns not multiples of 4 or of the row block).
TEST(Calibration, InterleavedSumsGiveThePlainComputationsBits) {
  Rng rng(17, 1);
  for (const auto& [rows, cols] : {std::pair<int, int>{19, 37}, {4, 130}, {33, 8}, {1, 3}}) {
    const size_t n = static_cast<size_t>(cols);
    const int samples = cols / 2 + 3;
    std::vector<double> xq(static_cast<size_t>(samples) * n), xf(xq.size());
    for (size_t i = 0; i < xq.size(); ++i) {
      xf[i] = rng.uniform_float();
      xq[i] = xf[i] + 0.01 * (rng.uniform_float() - 0.5);
    }
    std::vector<double> h(n * n, 0.0), c(n * n, 0.0);
    for (int s = 0; s < samples; ++s)
      for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j) {
          h[i * n + j] += xq[s * n + i] * xq[s * n + j];
          c[i * n + j] += xq[s * n + i] * xf[s * n + j];
        }
    const std::vector<float> w = random_matrix(rng, static_cast<size_t>(rows) * n, -1, 1);
    std::vector<float> compensated;
    ASSERT_TRUE(models::compensate_rows(rows, cols, w.data(), h, c, &compensated).ok());
    EXPECT_EQ(compensated, plain_compensation(rows, n, w, h, c)) << rows << " x " << cols;
    std::vector<int8_t> q(static_cast<size_t>(rows) * n);
    std::vector<float> scales(static_cast<size_t>(rows));
    std::vector<double> h_io = h;
    ASSERT_TRUE(
        models::gptq_round_rows(rows, cols, compensated.data(), &h_io, q.data(), scales.data())
            .ok());
    EXPECT_EQ(q, plain_gptq(rows, n, compensated, h, scales)) << rows << " x " << cols;
  }
}

TEST(Gptq, BadArgumentsAreStatuses) {
  std::vector<double> h(4, 0.0);
  float w[4] = {}, scales[2] = {};
  int8_t q[4] = {};
  EXPECT_FALSE(models::gptq_round_rows(2, 2, w, nullptr, q, scales).ok());
  EXPECT_FALSE(models::gptq_round_rows(2, 3, w, &h, q, scales).ok());  // H is not 3 x 3
  EXPECT_FALSE(models::gptq_round_rows(0, 2, w, &h, q, scales).ok());
  // All-zero inputs (H = 0) are allowed: every weight is as good as any other, plain rounding.
  EXPECT_TRUE(models::gptq_round_rows(2, 2, w, &h, q, scales).ok());
}

struct Bound {
  std::vector<uint8_t> bytes;
  WeightFile file;
  std::vector<uint8_t> region;
  Arena arena;
  models::InferenceNetwork net;
  explicit Bound(std::vector<uint8_t> b) : bytes(std::move(b)) {
    EXPECT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
    Plan plan;
    models::InferenceNetwork::plan(file, "q", plan);
    region.resize(plan.total_bytes() + 64);
    void* base = region.data() + (64 - reinterpret_cast<uintptr_t>(region.data()) % 64) % 64;
    arena = Arena(base, plan.total_bytes());
    EXPECT_TRUE(net.bind(file, "q", arena).ok());
  }
};

// The whole calibration on the reference-initialised DQN and the 4x4 grid's 16 frames: the file
// is a valid int8 file of the usual size, the runtime's Q on the frames is what the report says,
// and calibration beats plain rounding.
TEST(CalibrateInt8, RuntimeAgreesWithTheReportAndBeatsPlainRounding) {
  Plan plan;
  models::NetworkConfig config;
  config.max_batch = 1;
  config.trainable = false;
  models::Network::plan(config, "ref", plan);
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  void* base = region.data() + (64 - reinterpret_cast<uintptr_t>(region.data()) % 64) % 64;
  Arena arena(base, plan.total_bytes());
  models::Network net;
  ASSERT_TRUE(net.bind(config, "ref", arena).ok());
  Rng rng(11, 1);
  net.initialise(rng);
  const float* parameters = net.parameters();

  GridNav grid;
  ASSERT_TRUE(GridNav::create(GridConfig::paper(4), &grid).ok());
  std::vector<uint8_t> frames(16 * kFrameBytes);
  for (int32_t cell = 1; cell <= 16; ++cell) {
    int32_t x = 0, y = 0;
    ASSERT_TRUE(grid.cell_position(cell, &x, &y).ok());
    ASSERT_TRUE(grid.place(x, y).ok());
    grid.observe(&frames[static_cast<size_t>(cell - 1) * kFrameBytes]);
  }
  models::CalibratedInt8 calibrated;
  ASSERT_TRUE(models::calibrate_int8(parameters, 4, frames.data(), 16, &calibrated).ok());
  EXPECT_EQ(calibrated.report.frames, 16);
  EXPECT_LT(calibrated.report.max_q_error_calibrated, 0.5 * calibrated.report.max_q_error_plain);

  std::vector<uint8_t> bytes, plain_bytes, f32_bytes;
  ASSERT_TRUE(models::build_rlsw_calibrated(parameters, 4, calibrated, &bytes).ok());
  ASSERT_TRUE(models::build_rlsw(parameters, 4, WeightDtype::kS8, &plain_bytes).ok());
  ASSERT_TRUE(models::build_rlsw(parameters, 4, WeightDtype::kF32, &f32_bytes).ok());
  EXPECT_EQ(bytes.size(), plain_bytes.size());
  Bound s8(bytes), plain(plain_bytes), f32(f32_bytes);
  ASSERT_EQ(s8.file.header().dtype, WeightDtype::kS8);
  // Biases are stored as calibrated: each one moved, none by much.
  for (int layer = 0; layer < models::kLayerCount; ++layer) {
    const models::ParameterTensor t = models::Network::tensor(4, 1, 2 * layer + 1);
    for (size_t i = 0; i < t.count; ++i) {
      EXPECT_EQ(s8.file.tensor(2 * layer + 1).f32()[i], calibrated.layers[layer].bias[i]);
      EXPECT_NEAR(calibrated.layers[layer].bias[i], parameters[t.offset + i], 0.05);
    }
  }
  double max_s8 = 0, max_plain = 0;
  for (int f = 0; f < 16; ++f) {
    const uint8_t* frame = &frames[static_cast<size_t>(f) * kFrameBytes];
    float q32[4], q8[4], qp[4];
    ASSERT_TRUE(f32.net.forward(frame, q32).ok());
    ASSERT_TRUE(s8.net.forward(frame, q8).ok());
    ASSERT_TRUE(plain.net.forward(frame, qp).ok());
    for (int a = 0; a < 4; ++a) {
      max_s8 = std::fmax(max_s8, std::fabs(double{q8[a]} - q32[a]));
      max_plain = std::fmax(max_plain, std::fabs(double{qp[a]} - q32[a]));
    }
  }
  // The report's f32 side scales conv1's sums per input, the runtime's once: a few ulps apart.
  EXPECT_NEAR(max_s8, calibrated.report.max_q_error_calibrated, 1e-6);
  EXPECT_NEAR(max_plain, calibrated.report.max_q_error_plain, 1e-6);
}

// At K = 2 frames of history: the walks' stacks follow the episode-start rule, and the exporter's
// calibration on them reports what the runtime computes through its own history along the walks
// and beats plain rounding.
TEST(CalibrateInt8, HistoryStacksOfTheWalksAreWhatTheRuntimeSees) {
  constexpr int k = 2;
  Plan plan;
  models::NetworkConfig config;
  config.max_batch = 1;
  config.trainable = false;
  config.history = k;
  models::Network::plan(config, "ref", plan);
  std::vector<uint8_t> region(plan.total_bytes() + 64);
  void* base = region.data() + (64 - reinterpret_cast<uintptr_t>(region.data()) % 64) % 64;
  Arena arena(base, plan.total_bytes());
  models::Network net;
  ASSERT_TRUE(net.bind(config, "ref", arena).ok());
  Rng rng(13, 1);
  net.initialise(rng);
  const float* parameters = net.parameters();

  tools::TaskChoice grid;
  grid.grid = GridConfig::paper(3);
  TaskWalk walk;
  ASSERT_TRUE(walk_task_choice(grid, 9, kRandomWalkSeed, &walk).ok());
  ASSERT_EQ(walk.route_steps, 3);  // 2N - 3
  ASSERT_EQ(walk.steps(), 12);
  EXPECT_EQ(walk.states[0], 1);
  EXPECT_EQ(walk.episode_start[0], 1);
  EXPECT_EQ(walk.episode_start[3], 1);  // the random walk starts an episode of its own
  std::vector<uint8_t> stacks;
  walk_stacks(walk, k, &stacks);
  const size_t in = 2 * kFrameBytes;
  for (int s : {0, 1, 3, 4}) {
    // Channel 0 is the step before (the step itself at an episode's start), channel 1 the step.
    const int before = walk.episode_start[static_cast<size_t>(s)] ? s : s - 1;
    for (int p = 0; p < kFrameBytes; p += 97) {
      ASSERT_EQ(stacks[s * in + 2 * p], walk.frames[static_cast<size_t>(before) * kFrameBytes + p]);
      ASSERT_EQ(stacks[s * in + 2 * p + 1], walk.frames[static_cast<size_t>(s) * kFrameBytes + p]);
    }
  }
  // The exporter's path for a run of this history on this task: it walks the same way.
  std::vector<uint8_t> bytes, f32_bytes;
  models::CalibrationReport report;
  std::string inputs;
  ASSERT_TRUE(
      build_rlsw_calibrated_for_history(parameters, 4, k, grid, 9, &bytes, &report, &inputs).ok());
  EXPECT_EQ(inputs, "12 stacks of 2 frames: the teacher's route (3) and a random walk (9)");
  EXPECT_EQ(report.frames, 12);
  EXPECT_LT(report.max_q_error_calibrated, 0.5 * report.max_q_error_plain);
  ASSERT_TRUE(models::build_rlsw(parameters, 4, k, WeightDtype::kF32, &f32_bytes).ok());
  Bound s8(bytes), f32(f32_bytes);
  EXPECT_EQ(s8.file.header().history, 2u);
  EXPECT_EQ(s8.net.history(), 2);
  double max_s8 = 0;
  for (int s = 0; s < walk.steps(); ++s) {
    const uint8_t* frame = &walk.frames[static_cast<size_t>(s) * kFrameBytes];
    const bool start = walk.episode_start[static_cast<size_t>(s)] != 0;
    float q32[4], q8[4];
    ASSERT_TRUE(f32.net.forward(frame, start, q32).ok());
    ASSERT_TRUE(s8.net.forward(frame, start, q8).ok());
    for (int a = 0; a < 4; ++a)
      max_s8 = std::fmax(max_s8, std::fabs(double{q8[a]} - q32[a]));
  }
  EXPECT_NEAR(max_s8, report.max_q_error_calibrated, 1e-6);
}

TEST(CalibrateInt8, BadArgumentsAreStatuses) {
  models::CalibratedInt8 out;
  const float p[1] = {};
  const uint8_t frame[kFrameBytes] = {};
  EXPECT_FALSE(models::calibrate_int8(nullptr, 4, frame, 1, &out).ok());
  EXPECT_FALSE(models::calibrate_int8(p, 4, frame, 0, &out).ok());
  EXPECT_FALSE(models::calibrate_int8(p, 0, frame, 1, &out).ok());
  EXPECT_FALSE(models::calibrate_int8(p, 4, 0, frame, 1, &out).ok());
  EXPECT_FALSE(models::calibrate_int8(p, 4, 9, frame, 1, &out).ok());
  // Calibrated layers that do not fit the network are refused by the writer.
  std::vector<uint8_t> bytes;
  EXPECT_FALSE(models::build_rlsw_calibrated(p, 4, out, &bytes).ok());
}

// Given int8 values must keep the file's rules: no -128, every scale finite and > 0.
TEST(RlswWriter, GivenInt8ValuesFollowTheFormatRules) {
  const float w[4] = {0.5f, -0.5f, 0.25f, 1.0f};
  int8_t values[4] = {64, -64, 32, 127};
  float scales[2] = {0.0078125f, 0.0078125f};
  models::RlswTensorInput t{"t.weight", 2, {2, 2}, w, true, values, scales};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, &t, 1, &bytes)
          .ok());
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
  EXPECT_EQ(file.tensor(0).s8()[1], -64);
  EXPECT_EQ(file.tensor(0).scales[1], 0.0078125f);
  values[2] = -128;
  EXPECT_FALSE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, &t, 1, &bytes)
          .ok());
  values[2] = 0;
  scales[1] = 0;
  EXPECT_FALSE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, &t, 1, &bytes)
          .ok());
  scales[1] = 1;
  t.scales = nullptr;
  EXPECT_FALSE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, &t, 1, &bytes)
          .ok());
}

}  // namespace
}  // namespace rls::tools
