#include "kernels/kernel_path.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__x86_64__)
#include <unistd.h>
#endif

namespace rls::kernels {
namespace {

TEST(KernelPath, NamesEveryPath) {
  EXPECT_STREQ(kernel_path_name(KernelPath::kScalar), "scalar");
  EXPECT_STREQ(kernel_path_name(KernelPath::kAvx2Fma), "avx2+fma");
  EXPECT_STREQ(kernel_path_name(KernelPath::kNeon), "neon");
  EXPECT_STREQ(kernel_path_name(KernelPath::kAvx512), "avx512");
  EXPECT_STREQ(kernel_path_name(KernelPath::kCortexMDsp), "cortexm-dsp");
  EXPECT_STREQ(kernel_path_name(KernelPath::kCortexMMve), "cortexm-mve");
  EXPECT_STREQ(kernel_path_name(static_cast<KernelPath>(42)), "unknown");
}

// The binary starts on RLS_KERNELS's path when it names one (the test main refuses a bad name),
// else on the best.
TEST(KernelPath, ActiveStartsOnTheDefaultPathAndCanBeForced) {
  const char* named = std::getenv("RLS_KERNELS");
  KernelPath want = best_kernel_path();
  if (named != nullptr && *named != '\0') {
    ASSERT_TRUE(parse_kernel_path(named, &want).ok());
  }
  EXPECT_EQ(default_kernel_path(), want);
  EXPECT_EQ(active_kernel_path(), want);
  ASSERT_TRUE(set_kernel_path(KernelPath::kScalar).ok());
  EXPECT_EQ(active_kernel_path(), KernelPath::kScalar);
  EXPECT_EQ(default_kernel_path(), want) << "forcing a path leaves the default alone";
  ASSERT_TRUE(set_kernel_path(want).ok());
  EXPECT_EQ(active_kernel_path(), want);
}

TEST(KernelPath, UnavailablePathIsUnimplemented) {
#if defined(__x86_64__)
  const KernelPath absent = KernelPath::kNeon;
#else
  const KernelPath absent = KernelPath::kAvx2Fma;
#endif
  const KernelPath before = active_kernel_path();
  const Status status = set_kernel_path(absent);
  EXPECT_EQ(status.code(), StatusCode::kUnimplemented);
  EXPECT_NE(std::strstr(status.message(), "not available"), nullptr) << status.message();
  EXPECT_EQ(active_kernel_path(), before);
  EXPECT_EQ(set_kernel_path(static_cast<KernelPath>(9)).code(), StatusCode::kUnimplemented);
}

TEST(KernelPath, ParsesEveryNameAndRefusesOthers) {
  const struct {
    const char* name;
    KernelPath path;
  } names[] = {{"scalar", KernelPath::kScalar},
               {"avx2", KernelPath::kAvx2Fma},
               {"avx2+fma", KernelPath::kAvx2Fma},
               {"avx512", KernelPath::kAvx512},
               {"neon", KernelPath::kNeon},
               {"cortexm-dsp", KernelPath::kCortexMDsp},
               {"cortexm-mve", KernelPath::kCortexMMve}};
  for (const auto& n : names) {
    KernelPath path = KernelPath::kScalar;
    ASSERT_TRUE(parse_kernel_path(n.name, &path).ok()) << n.name;
    EXPECT_EQ(path, n.path) << n.name;
    EXPECT_STREQ(kernel_path_name(path), n.path == KernelPath::kAvx2Fma ? "avx2+fma" : n.name);
  }
  for (const char* bad : {"", "AVX512", "avx", "sse", "avx512 "}) {
    KernelPath path = KernelPath::kNeon;
    const Status status = parse_kernel_path(bad, &path);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(std::strstr(status.message(), "avx512, avx2, scalar"), nullptr) << status.message();
    EXPECT_EQ(path, KernelPath::kNeon) << "a refused name must not change the output";
  }
  EXPECT_EQ(parse_kernel_path(nullptr, nullptr).code(), StatusCode::kInvalidArgument);
}

TEST(KernelPath, SelectForcesAKnownPathOnly) {
  ASSERT_TRUE(select_kernel_path("scalar").ok());
  EXPECT_EQ(active_kernel_path(), KernelPath::kScalar);
  EXPECT_EQ(select_kernel_path("mmx").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(active_kernel_path(), KernelPath::kScalar);
  ASSERT_TRUE(set_kernel_path(default_kernel_path()).ok());
}

#if defined(__x86_64__)
// The best path follows the CPU's own report (GCC's cpuid reading, independent of ours): AVX-512
// (F, DQ, BW, VL) first, then AVX2+FMA.
TEST(KernelPath, X86ChoosesTheWidestPathTheCpuHas) {
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
                      __builtin_cpu_supports("avx512vl");
  EXPECT_EQ(kernel_path_supported(KernelPath::kAvx2Fma), avx2);
  EXPECT_EQ(kernel_path_supported(KernelPath::kAvx512), avx512);
  const KernelPath want =
      avx512 ? KernelPath::kAvx512 : (avx2 ? KernelPath::kAvx2Fma : KernelPath::kScalar);
  EXPECT_EQ(best_kernel_path(), want);
  EXPECT_FALSE(kernel_path_supported(KernelPath::kNeon));
  EXPECT_FALSE(kernel_path_supported(KernelPath::kCortexMDsp));
  EXPECT_FALSE(kernel_path_supported(KernelPath::kCortexMMve));
  EXPECT_EQ(cpu_has_avx512_vnni(), avx512 && __builtin_cpu_supports("avx512vnni"));
}

// The L2 size the GEMM blocks are cut from, against the C library's own reading where it has
// one (glibc decodes the cache descriptors itself).
TEST(KernelPath, X86L2SizeIsTheCpusOwn) {
  const long libc = sysconf(_SC_LEVEL2_CACHE_SIZE);
  if (libc <= 0) GTEST_SKIP() << "the C library does not report the L2 size here";
  EXPECT_EQ(cpu_l2_cache_bytes(), static_cast<size_t>(libc));
}
#endif

// A runner that runs every worker inline: something to install, no thread needed.
class InlineRunner final : public ParallelRunner {
 public:
  int worker_count() const override { return 2; }
  void run(ParallelTask task, void* context) override {
    for (int w = 0; w < worker_count(); ++w)
      task(context, w, worker_count());
  }
};

TEST(KernelPath, RunnerDefaultsToNullAndIsSettable) {
  EXPECT_EQ(parallel_runner(), nullptr);
  InlineRunner runner;
  set_parallel_runner(&runner);
  EXPECT_EQ(parallel_runner(), &runner);
  set_parallel_runner(nullptr);
  EXPECT_EQ(parallel_runner(), nullptr);
  {
    // PathScope with a runner sets it for its scope and puts the previous one back.
    PathScope scope(active_kernel_path(), &runner);
    EXPECT_EQ(parallel_runner(), &runner);
  }
  EXPECT_EQ(parallel_runner(), nullptr);
}

}  // namespace
}  // namespace rls::kernels
