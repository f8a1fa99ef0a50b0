#include "tools/bench/openblas_sgemm.h"

#if defined(RLS_BENCH_HAVE_OPENBLAS)
// Declared here rather than through cblas.h: Debian installs several cblas.h (reference,
// openblas-pthread, openblas-openmp) and which one the include path finds first varies, while
// these symbols and the CBLAS enum values are the same in every OpenBLAS.
extern "C" {
void cblas_sgemm(int order, int trans_a, int trans_b, int m, int n, int k, float alpha,
                 const float* a, int lda, const float* b, int ldb, float beta, float* c, int ldc);
void openblas_set_num_threads(int threads);
char* openblas_get_config(void);
char* openblas_get_corename(void);
}
namespace {
constexpr int kCblasRowMajor = 101;
constexpr int kCblasNoTrans = 111;
constexpr int kCblasTrans = 112;
}  // namespace
#endif

namespace rls::tools::bench {

#if defined(RLS_BENCH_HAVE_OPENBLAS)
bool openblas_available() {
  return true;
}
std::string openblas_config() {
  const char* config = openblas_get_config();
  return config == nullptr ? "OpenBLAS" : config;
}
std::string openblas_coretype() {
  const char* name = openblas_get_corename();
  return name == nullptr ? "" : name;
}
void openblas_set_threads(int threads) {
  openblas_set_num_threads(threads);
}
void openblas_sgemm(const kernels::GemmShape& s, const float* a, const float* b, float* c) {
  cblas_sgemm(kCblasRowMajor, s.trans_a ? kCblasTrans : kCblasNoTrans,
              s.trans_b ? kCblasTrans : kCblasNoTrans, s.m, s.n, s.k, s.alpha, a, s.lda, b, s.ldb,
              s.beta, c, s.ldc);
}
#else
bool openblas_available() {
  return false;
}
std::string openblas_config() {
  return "";
}
std::string openblas_coretype() {
  return "";
}
void openblas_set_threads(int) {}
void openblas_sgemm(const kernels::GemmShape&, const float*, const float*, float*) {}
#endif

}  // namespace rls::tools::bench
