#include "tools/bench/gemm_cases.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "kernels/kernel_path.h"
#include "models/network_layers.h"
#include "tools/bench/openblas_sgemm.h"

namespace rls::tools::bench {
namespace {

size_t a_floats(const kernels::GemmShape& s) {
  return static_cast<size_t>(s.trans_a ? s.k : s.m) * s.lda;
}
size_t b_floats(const kernels::GemmShape& s) {
  return static_cast<size_t>(s.trans_b ? s.n : s.k) * s.ldb;
}
size_t c_floats(const kernels::GemmShape& s) {
  return static_cast<size_t>(s.m) * s.ldc;
}

// max |x - y| / max |y| over n floats.
double relative_difference(const float* x, const float* y, size_t n) {
  double diff = 0, scale = 0;
  for (size_t i = 0; i < n; ++i) {
    diff = std::fmax(diff, std::fabs(static_cast<double>(x[i]) - y[i]));
    scale = std::fmax(scale, std::fabs(static_cast<double>(y[i])));
  }
  return scale > 0 ? diff / scale : diff;
}

// One thread on the AVX2+FMA path, the active path restored after (kernels::PathScope); false
// (after a line on stderr) if the GEMM fails or the path cannot be set.
bool time_avx2(const TimingOptions& options, const StepGemm& gemm, const float* a, const float* b,
               const float* c_active, GemmResult* r) {
  const kernels::GemmShape& s = gemm.shape;
  const kernels::PathScope avx2(kernels::KernelPath::kAvx2Fma);
  if (!avx2.status().ok()) {
    std::fprintf(stderr, "rlshape-bench: %s: avx2+fma path: %s\n", gemm.name,
                 avx2.status().message());
    return false;
  }
  // Queried under the path: its blocking, and so its scratch, may differ.
  const size_t scratch_bytes = kernels::f32_gemm_scratch_bytes(s);
  AlignedBuffer scratch(scratch_bytes);
  AlignedBuffer c(c_floats(s) * sizeof(float));
  Status status;
  bool ok = false;
  const Timing timing = time_median(
      options,
      [&] {
        status = kernels::f32_gemm(s, a, b, c.floats(), kernels::GemmEpilogue{}, scratch.data(),
                                   scratch_bytes);
        return status.ok();
      },
      &ok);
  if (!ok) {
    std::fprintf(stderr, "rlshape-bench: %s on avx2+fma: %s\n", gemm.name, status.message());
    return false;
  }
  r->avx2_gflops = gemm.gflop() / (timing.median_ms * 1e-3);
  r->avx2_rel_diff = relative_difference(c.floats(), c_active, c_floats(s));
  return true;
}

}  // namespace

Avx2Figures avx2_side_by_side() {
  const kernels::KernelPath active = kernels::active_kernel_path();
  if (active == kernels::KernelPath::kAvx2Fma) return Avx2Figures::kSame;
  return kernels::kernel_path_supported(kernels::KernelPath::kAvx2Fma) ? Avx2Figures::kMeasured
                                                                       : Avx2Figures::kAbsent;
}

kernels::Conv2dShape dqn_conv_shape(int layer, int batch, int history) {
  return models::layers::conv_shape(layer, batch, history);
}

const char* gemm_role_name(GemmRole role) {
  switch (role) {
    case GemmRole::kForward:
      return "forward";
    case GemmRole::kWeightGrad:
      return "weight_grad";
    case GemmRole::kInputGrad:
      return "input_grad";
  }
  return "?";
}

double StepGemm::gflop() const {
  return 2.0 * shape.m * shape.n * static_cast<double>(shape.k) * 1e-9;
}

std::vector<StepGemm> step_gemms(int batch, int actions, int history) {
  std::vector<StepGemm> g;
  static const char* const kFwd[3] = {"conv1.fwd", "conv2.fwd", "conv3.fwd"};
  static const char* const kDw[3] = {"conv1.dW", "conv2.dW", "conv3.dW"};
  static const char* const kDx[3] = {"conv1.dX", "conv2.dX", "conv3.dX"};
  // Forward: im2col rows x W^T (weights [out_c][patch]), then fc1, out (weights [out][in]).
  for (int l = 0; l < 3; ++l) {
    const kernels::Conv2dShape c = dqn_conv_shape(l, batch, history);
    const int rows = c.batch * c.out_h() * c.out_w();
    g.push_back({kFwd[l], GemmRole::kForward, kernels::GemmShape::nt(rows, c.out_c, c.patch()), 2});
  }
  g.push_back(
      {"fc1.fwd", GemmRole::kForward, models::layers::fc_forward_shape(batch, kFc1In, kFc1Out), 2});
  g.push_back({"out.fwd", GemmRole::kForward,
               models::layers::fc_forward_shape(batch, kFc1Out, actions), 2});
  // Backward, in the order Network::backward runs it.
  g.push_back({"out.dW", GemmRole::kWeightGrad,
               models::layers::fc_weight_grad_shape(batch, kFc1Out, actions), 1});
  g.push_back({"out.dX", GemmRole::kInputGrad,
               models::layers::fc_input_grad_shape(batch, kFc1Out, actions), 1});
  g.push_back({"fc1.dW", GemmRole::kWeightGrad,
               models::layers::fc_weight_grad_shape(batch, kFc1In, kFc1Out), 1});
  g.push_back({"fc1.dX", GemmRole::kInputGrad,
               models::layers::fc_input_grad_shape(batch, kFc1In, kFc1Out), 1});
  for (int l = 2; l >= 0; --l) {
    const kernels::Conv2dShape c = dqn_conv_shape(l, batch, history);
    const int rows = c.batch * c.out_h() * c.out_w();
    // dW^T[patch x out_c] = cols^T dY (conv2d's way round: im2col read in place as trans_a).
    g.push_back(
        {kDw[l], GemmRole::kWeightGrad, kernels::GemmShape::tn(c.patch(), c.out_c, rows), 1});
    if (l > 0) {
      // dcols[rows x patch] = dY W, then col2im.
      g.push_back(
          {kDx[l], GemmRole::kInputGrad, kernels::GemmShape::nn(rows, c.patch(), c.out_c), 1});
    }
  }
  return g;
}

double step_gflop(const std::vector<StepGemm>& gemms) {
  double total = 0;
  for (const StepGemm& g : gemms)
    total += g.gflop() * g.per_step;
  return total;
}

double forward_gflop(const std::vector<StepGemm>& gemms) {
  double total = 0;
  for (const StepGemm& g : gemms) {
    if (g.role == GemmRole::kForward) total += g.gflop();
  }
  return total;
}

bool run_gemm_cases(const TimingOptions& options, int history, ParallelRunner* pool,
                    std::vector<GemmResult>* results) {
  Rng rng(42, 7);
  for (const StepGemm& gemm : step_gemms(32, 4, history)) {
    const kernels::GemmShape& s = gemm.shape;
    GemmResult r;
    r.gemm = gemm;
    AlignedBuffer a(a_floats(s) * sizeof(float));
    AlignedBuffer b(b_floats(s) * sizeof(float));
    AlignedBuffer c[2] = {AlignedBuffer(c_floats(s) * sizeof(float)),
                          AlignedBuffer(c_floats(s) * sizeof(float))};
    AlignedBuffer c_blas(c_floats(s) * sizeof(float));
    fill_uniform(a.floats(), a_floats(s), rng);
    fill_uniform(b.floats(), b_floats(s), rng);
    const bool blas = openblas_available();
    for (int t = 0; t < 2; ++t) {
      // The runner first: the scratch query counts its workers.
      kernels::set_parallel_runner(t == 0 ? nullptr : pool);
      const size_t scratch_bytes = kernels::f32_gemm_scratch_bytes(s);
      AlignedBuffer scratch(scratch_bytes);
      float* out = c[t].floats();
      Status status;
      auto rlshape_call = [&] {
        status = kernels::f32_gemm(s, a.floats(), b.floats(), out, kernels::GemmEpilogue{},
                                   scratch.data(), scratch_bytes);
        return status.ok();
      };
      auto blas_call = [&] {
        openblas_sgemm(s, a.floats(), b.floats(), c_blas.floats());
        return true;
      };
      bool ok = false;
      Timing rls_timing, blas_timing;
      if (blas && t == 0) {
        // One thread: alternate the two, sample by sample, so a shared machine's load falls on
        // both alike.
        openblas_set_threads(1);
        time_pair(options, rlshape_call, blas_call, &rls_timing, &blas_timing, &ok);
      } else {
        // Two threads run one after the other: OpenBLAS's idle workers spin for a while after
        // each call and would take the second core from rlshape's pool.
        rls_timing = time_median(options, rlshape_call, &ok);
        if (ok && blas) {
          openblas_set_threads(2);
          blas_timing = time_median(options, blas_call, &ok);
          openblas_set_threads(1);
        }
      }
      if (!ok) {
        kernels::set_parallel_runner(nullptr);
        std::fprintf(stderr, "rlshape-bench: %s: %s\n", gemm.name, status.message());
        return false;
      }
      r.rlshape_ms[t] = rls_timing.median_ms;
      r.rlshape_gflops[t] = gemm.gflop() / (rls_timing.median_ms * 1e-3);
      if (blas) r.openblas_gflops[t] = gemm.gflop() / (blas_timing.median_ms * 1e-3);
      if (t == 0) {
        r.rlshape_gflops_cpu = gemm.gflop() / (rls_timing.cpu_median_ms * 1e-3);
        if (blas) r.openblas_gflops_cpu = gemm.gflop() / (blas_timing.cpu_median_ms * 1e-3);
      }
    }
    kernels::set_parallel_runner(nullptr);
    r.threads_identical = std::memcmp(c[0].data(), c[1].data(), c_floats(s) * sizeof(float)) == 0;
    if (blas) {
      // A sanity check that both computed the same product (not a test: the kernels' tests are).
      openblas_sgemm(s, a.floats(), b.floats(), c_blas.floats());
      r.rel_diff_vs_openblas = relative_difference(c[0].floats(), c_blas.floats(), c_floats(s));
    }
    const Avx2Figures avx2 = avx2_side_by_side();
    if (avx2 == Avx2Figures::kSame) {
      r.avx2_gflops = r.rlshape_gflops[0];
      r.avx2_rel_diff = 0;
    } else if (avx2 == Avx2Figures::kMeasured &&
               !time_avx2(options, gemm, a.floats(), b.floats(), c[0].floats(), &r)) {
      return false;
    }
    results->push_back(r);
  }
  return true;
}

}  // namespace rls::tools::bench
