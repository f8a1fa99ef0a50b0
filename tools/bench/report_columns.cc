// The columns of the report's tables of cases (report_fields.h): each step GEMM, each
// convolution kernel, each epoch case; in the JSON's order, each with its slot in the text row.
#include <cstdio>
#include <string>

#include "tools/bench/report_fields.h"

namespace rls::tools::bench {
namespace {

using L = TextLine;
using R = const BenchReport&;
using G = const GemmResult&;
using C = const ConvResult&;
using E = const EpochCase&;

std::string gemm_op(const kernels::GemmShape& s) {
  return {s.trans_a ? 'T' : 'N', s.trans_b ? 'T' : 'N'};
}

std::vector<Column<GemmResult>> all_gemm_columns() {
  return {
      {"name", [](R, G g) { return as_text(g.gemm.name); }, row_at(0, -10)},
      {"shape",
       [](R, G g) {
         const kernels::GemmShape& s = g.gemm.shape;
         char shape[96];
         std::snprintf(shape, sizeof(shape), "%dx%dx%d %s", s.m, s.n, s.k, gemm_op(s).c_str());
         return as_text(shape);
       },
       kJsonOnly},
      {"role", [](R, G g) { return as_text(gemm_role_name(g.gemm.role)); }, kJsonOnly},
      {"m", [](R, G g) { return as_integer(g.gemm.shape.m); }, row_at(1, 6)},
      {"n", [](R, G g) { return as_integer(g.gemm.shape.n); }, row_at(2, 5)},
      {"k", [](R, G g) { return as_integer(g.gemm.shape.k); }, row_at(3, 6)},
      {nullptr, [](R, G g) { return as_text(gemm_op(g.gemm.shape)); }, row_at(4)},
      {"trans_a", [](R, G g) { return as_flag(g.gemm.shape.trans_a); }, kJsonOnly},
      {"trans_b", [](R, G g) { return as_flag(g.gemm.shape.trans_b); }, kJsonOnly},
      {"per_step", [](R, G g) { return as_integer(g.gemm.per_step); }, kJsonOnly},
      {"gflop", [](R, G g) { return as_number(g.gemm.gflop()); }, kJsonOnly},
      {nullptr, [](R, G g) { return as_number(g.gemm.gflop() * 1e3); }, row_at(5, 7, 1)},
      {"rlshape_gflops", [](R, G g) { return as_number(g.rlshape_gflops[0]); }, row_at(6, 8, 1)},
      {"openblas_gflops", [](R, G g) { return as_number(g.openblas_gflops[0]); }, row_at(7, 8, 1)},
      {"rlshape_gflops_2t", [](R, G g) { return as_number(g.rlshape_gflops[1]); }, row_at(9, 8, 1)},
      {"openblas_gflops_2t", [](R, G g) { return as_number(g.openblas_gflops[1]); },
       row_at(10, 8, 1)},
      {"ratio_vs_openblas",
       [](R, G g) { return as_number(ratio(g.rlshape_gflops[0], g.openblas_gflops[0])); },
       row_at(8, 6, 2)},
      {nullptr, [](R, G g) { return as_number(ratio(g.rlshape_gflops[1], g.openblas_gflops[1])); },
       row_at(11, 6, 2)},
      {"rlshape_gflops_cpu", [](R, G g) { return as_number(g.rlshape_gflops_cpu); },
       row_at(12, 8, 1)},
      {"openblas_gflops_cpu", [](R, G g) { return as_number(g.openblas_gflops_cpu); },
       row_at(13, 8, 1)},
      {nullptr,
       [](R, G g) { return as_number(ratio(g.rlshape_gflops_cpu, g.openblas_gflops_cpu)); },
       row_at(14, 6, 2)},
      {"rlshape_ms", [](R, G g) { return as_number(g.rlshape_ms[0]); }, kJsonOnly},
      {"rlshape_ms_2t", [](R, G g) { return as_number(g.rlshape_ms[1]); }, kJsonOnly},
      {"fma_efficiency",
       [](R r, G g) { return as_number(ratio(g.rlshape_gflops[0], active_fma_peak(r, false))); },
       kJsonOnly},
      {"threads_identical", [](R, G g) { return as_flag(g.threads_identical); },
       flag_at(L::kRow, 16, "yes", "NO")},
      {"rel_diff_vs_openblas", [](R, G g) { return as_number(g.rel_diff_vs_openblas); }, kJsonOnly},
      {"rlshape_gflops_avx2", [](R, G g) { return as_number(g.avx2_gflops); }, row_at(15, 8, 1)},
      {"rel_diff_avx2_vs_active", [](R, G g) { return as_number(g.avx2_rel_diff); }, kJsonOnly},
  };
}

std::vector<Column<ConvResult>> all_conv_columns() {
  return {
      {"name", [](R, C c) { return as_text(c.name); }, row_at(0, -22)},
      {"gflop", [](R, C c) { return as_number(c.gflop); }, kJsonOnly},
      {nullptr, [](R, C c) { return as_number(c.gflop * 1e3); }, row_at(1, 7, 1)},
      {"ms_1t", [](R, C c) { return as_number(c.ms[0]); }, row_at(2, 8, 3)},
      {"ms_2t", [](R, C c) { return as_number(c.ms[1]); }, row_at(4, 8, 3)},
      {"gflops_1t", [](R, C c) { return as_number(c.gflops[0]); }, row_at(3, 8, 1)},
      {"gflops_2t", [](R, C c) { return as_number(c.gflops[1]); }, row_at(5, 8, 1)},
      {nullptr, [](R, C c) { return as_number(ratio(c.ms[0], c.ms[1])); }, row_at(6, 7, 2)},
      {"threads_identical", [](R, C c) { return as_flag(c.threads_identical); },
       flag_at(L::kRow, 7, "yes", "NO")},
  };
}

std::vector<Column<EpochCase>> all_epoch_columns() {
  return {
      {"key", [](R, E c) { return as_text(c.key); }, row_at(0, -24)},
      {"grid", [](R, E c) { return as_integer(c.grid); }, kJsonOnly},
      {"threads", [](R, E c) { return as_integer(c.threads); }, kJsonOnly},
      {"seconds", [](R, E c) { return as_number(c.seconds); }, row_at(1, 8, 2)},
      {"cpu_seconds", [](R, E c) { return as_number(c.cpu_seconds); }, row_at(2, 8, 2)},
      {"epsilon_start", [](R, E c) { return as_number(c.epsilon_start); }, row_at(3, 5, 3)},
      {"epsilon_end", [](R, E c) { return as_number(c.epsilon_end); }, row_at(4, 5, 3)},
      {"grad_steps", [](R, E c) { return as_integer(c.grad_steps); }, row_at(5, 10)},
      {"target_updates", [](R, E c) { return as_integer(c.target_updates); }, row_at(6, 7)},
      {"test_success", [](R, E c) { return as_flag(c.test_success); },
       flag_at(L::kRow, 7, "success", "fail")},
      {"repeats_identical", [](R, E c) { return as_flag(c.repeats_identical); },
       flag_at(L::kRow, 8, "", "  (REPEATS DIFFER)")},
  };
}

}  // namespace

const std::vector<Column<GemmResult>>& gemm_columns() {
  static const std::vector<Column<GemmResult>> columns = all_gemm_columns();
  return columns;
}

const std::vector<Column<ConvResult>>& conv_columns() {
  static const std::vector<Column<ConvResult>> columns = all_conv_columns();
  return columns;
}

const std::vector<Column<EpochCase>>& epoch_columns() {
  static const std::vector<Column<EpochCase>> columns = all_epoch_columns();
  return columns;
}

}  // namespace rls::tools::bench
