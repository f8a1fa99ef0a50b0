// The kernel table: one per path, what the dispatchers read, and what logs print.
#include "kernels/kernel_table.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "tests/kernels/kernel_test_util.h"

namespace rls::kernels {
namespace {

using testing::paths_under_test;
using testing::PathScope;

// Every SIMD path of this build has its own code in every entry: none is left to the scalar
// reference (the goal the table makes visible), and each entry names that path's ISA.
TEST(KernelTable, SimdPathsHaveNoScalarEntry) {
  for (KernelPath path : paths_under_test()) {
    const KernelTable& table = kernel_table_for(path);
    EXPECT_EQ(table.path, path);
    KernelEntryInfo entries[kKernelEntryCount];
    kernel_table_entries(table, entries);
    for (const KernelEntryInfo& e : entries) {
      ASSERT_NE(e.name, nullptr);
      ASSERT_NE(e.isa, nullptr);
      if (path == KernelPath::kScalar) {
        EXPECT_STREQ(e.isa, "scalar") << e.name;
      } else if (path == KernelPath::kAvx512) {
        // The int16 layers run AVX2's micro-kernel unless the CPU has VNNI.
        const bool int16 = std::strncmp(e.name, "s16", 3) == 0;
        EXPECT_STREQ(e.isa, int16 ? (cpu_has_avx512_vnni() ? "avx512-vnni" : "avx2+fma") : "avx512")
            << e.name;
      } else {
        EXPECT_STREQ(e.isa, kernel_path_name(path)) << e.name;
      }
    }
    if (path != KernelPath::kScalar) {
      EXPECT_EQ(kernel_table_scalar_entries(table), 0);
    }
  }
}

// Every entry a dispatcher calls is set (null is allowed only where the dispatcher runs the
// reference itself: the scalar path's small GEMM and int16 layers).
TEST(KernelTable, EntriesAreSet) {
  for (KernelPath path : paths_under_test()) {
    const KernelTable& t = kernel_table_for(path);
    EXPECT_GE(t.gemm_mr, 1);
    EXPECT_GE(t.gemm_nr, 1);
    EXPECT_NE(t.gemm_worker_scratch, nullptr);
    EXPECT_NE(t.gemm.fn, nullptr);
    EXPECT_NE(t.gemv_rows.fn, nullptr);
    EXPECT_NE(t.im2col.fn, nullptr);
    EXPECT_NE(t.col2im_add.fn, nullptr);
    EXPECT_NE(t.from_u8.fn, nullptr);
    EXPECT_NE(t.bias_relu.fn, nullptr);
    EXPECT_NE(t.relu_backward.fn, nullptr);
    EXPECT_NE(t.column_sum.fn, nullptr);
    EXPECT_NE(t.centred_rmsprop.fn, nullptr);
    EXPECT_NE(t.f32_conv2d_direct.fn, nullptr);
    EXPECT_NE(t.f32_conv2d_direct_u8.fn, nullptr);
    EXPECT_NE(t.f32_dense_direct.fn, nullptr);
    if (path != KernelPath::kScalar) {
      EXPECT_NE(t.gemm_small.fn, nullptr);
      EXPECT_NE(t.s16s8_gemv.fn, nullptr);
    }
  }
}

// kernel_table() follows the active path.
TEST(KernelTable, ActiveTableFollowsThePath) {
  for (KernelPath path : paths_under_test()) {
    PathScope scope(path, 1);
    EXPECT_EQ(&kernel_table(), &kernel_table_for(path));
  }
}

// The line logs print: the path, the GEMM tile, every entry by name, and on a SIMD path the
// list of scalar entries ("none" when there is none); truncation still terminates the text.
TEST(KernelTable, DescriptionNamesThePathEveryEntryAndTheScalarOnes) {
  for (KernelPath path : paths_under_test()) {
    const KernelTable& t = kernel_table_for(path);
    char line[1024];
    const int n = kernel_table_describe(t, line, sizeof line);
    ASSERT_GT(n, 0);
    ASSERT_LT(static_cast<size_t>(n), sizeof line);
    EXPECT_EQ(std::strlen(line), static_cast<size_t>(n));
    const std::string text = line;
    EXPECT_EQ(text.rfind(std::string(kernel_path_name(path)) + ": gemm ", 0), 0u) << text;
    KernelEntryInfo entries[kKernelEntryCount];
    kernel_table_entries(t, entries);
    for (const KernelEntryInfo& e : entries) {
      // The blocked GEMM also names its tile.
      const std::string tile =
          std::strcmp(e.name, "gemm") == 0
              ? std::to_string(t.gemm_mr) + "x" + std::to_string(t.gemm_nr) + " "
              : "";
      EXPECT_NE(text.find(std::string(e.name) + " " + tile + e.isa), std::string::npos) << e.name;
    }
    if (path == KernelPath::kScalar) {
      EXPECT_EQ(text.find("scalar entries"), std::string::npos) << text;
    } else {
      EXPECT_NE(text.find("; scalar entries: none"), std::string::npos) << text;
    }
    char tiny[16];
    EXPECT_EQ(kernel_table_describe(t, tiny, sizeof tiny), n);
    EXPECT_EQ(std::strlen(tiny), sizeof tiny - 1);
    EXPECT_EQ(std::strncmp(tiny, line, sizeof tiny - 1), 0);
  }
}

}  // namespace
}  // namespace rls::kernels
