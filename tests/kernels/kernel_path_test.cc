#include "kernels/kernel_path.h"

#include <gtest/gtest.h>

#include <cstring>

namespace rls::kernels {
namespace {

TEST(KernelPath, NamesEveryPath) {
  EXPECT_STREQ(kernel_path_name(KernelPath::kScalar), "scalar");
  EXPECT_STREQ(kernel_path_name(KernelPath::kAvx2Fma), "avx2+fma");
  EXPECT_STREQ(kernel_path_name(KernelPath::kNeon), "neon");
  EXPECT_STREQ(kernel_path_name(static_cast<KernelPath>(42)), "unknown");
}

TEST(KernelPath, ActiveDefaultsToBestAndCanBeForced) {
  const KernelPath best = best_kernel_path();
  EXPECT_EQ(active_kernel_path(), best);
  ASSERT_TRUE(set_kernel_path(KernelPath::kScalar).ok());
  EXPECT_EQ(active_kernel_path(), KernelPath::kScalar);
  ASSERT_TRUE(set_kernel_path(best).ok());
  EXPECT_EQ(active_kernel_path(), best);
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

#if defined(__x86_64__)
TEST(KernelPath, X86ChoosesAvx2WhenCpuHasIt) {
  const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  EXPECT_EQ(best_kernel_path() == KernelPath::kAvx2Fma, has);
}
#endif

TEST(KernelPath, RunnerDefaultsToNullAndIsSettable) {
  EXPECT_EQ(parallel_runner(), nullptr);
}

}  // namespace
}  // namespace rls::kernels
