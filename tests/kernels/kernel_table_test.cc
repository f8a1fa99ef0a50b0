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

// The entries that are the same portable code on every path (no SIMD version yet): the int8
// file's loops around the SIMD micro-kernels. A SIMD path serves every other entry with its own
// code, and the table says which is which.
bool portable_entry(const char* name) {
  for (const char* portable : {"s16_conv2d", "s16_dense", "s16_quantize", "s16_widen_u8",
                               "s8_conv2d", "s8w_conv2d", "s8w_dense"}) {
    if (std::strcmp(name, portable) == 0) return true;
  }
  return false;
}
constexpr int kPortableEntries = 7;

// Every SIMD path of this build has its own code in every entry but the portable ones, and each
// entry names that path's ISA; the portable ones are named "scalar", and only they.
TEST(KernelTable, SimdPathsHaveOwnCodeInEveryEntryButThePortableOnes) {
  for (KernelPath path : paths_under_test()) {
    const KernelTable& table = kernel_table_for(path);
    EXPECT_EQ(table.path, path);
    KernelEntryInfo entries[kKernelEntryCount];
    kernel_table_entries(table, entries);
    int portable = 0;
    int scalar = 0;
    for (const KernelEntryInfo& e : entries) {
      ASSERT_NE(e.name, nullptr);
      ASSERT_NE(e.isa, nullptr);
      portable += portable_entry(e.name) ? 1 : 0;
      scalar += std::strcmp(e.isa, "scalar") == 0 ? 1 : 0;
      if (path == KernelPath::kScalar || portable_entry(e.name)) {
        EXPECT_STREQ(e.isa, "scalar") << e.name;
      } else if (path == KernelPath::kAvx512 && std::strcmp(e.name, "s16s8_gemv") == 0) {
        // The int16 layers run AVX2's micro-kernel unless the CPU has VNNI.
        EXPECT_STREQ(e.isa, cpu_has_avx512_vnni() ? "avx512-vnni" : "avx2+fma") << e.name;
      } else {
        EXPECT_STREQ(e.isa, kernel_path_name(path)) << e.name;
      }
    }
    EXPECT_EQ(portable, kPortableEntries);
    EXPECT_EQ(scalar, path == KernelPath::kScalar ? kKernelEntryCount : kPortableEntries);
  }
}

// The one list gives every entry once, in the order logs print them.
TEST(KernelTable, EntryNamesAreUniqueAndStartWithTheGemm) {
  KernelEntryInfo entries[kKernelEntryCount];
  kernel_table_entries(kernel_table_for(KernelPath::kScalar), entries);
  EXPECT_STREQ(entries[0].name, "gemm");
  for (int i = 0; i < kKernelEntryCount; ++i)
    for (int j = i + 1; j < kKernelEntryCount; ++j)
      EXPECT_STRNE(entries[i].name, entries[j].name);
}

// Every entry a dispatcher calls is set (null is allowed only for the scalar path's small GEMM,
// which the dispatcher then skips, and its int16 GEMV, which only the host drivers call).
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
    EXPECT_NE(t.s16_conv2d.fn, nullptr);
    EXPECT_NE(t.s16_dense.fn, nullptr);
    EXPECT_NE(t.s16_quantize.fn, nullptr);
    EXPECT_NE(t.s16_widen_u8.fn, nullptr);
    EXPECT_NE(t.s8_conv2d.fn, nullptr);
    EXPECT_NE(t.s8w_conv2d.fn, nullptr);
    EXPECT_NE(t.s8w_dense.fn, nullptr);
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
// list of scalar entries (exactly the portable ones); truncation still terminates the text.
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
      std::string scalar;
      for (const KernelEntryInfo& e : entries) {
        if (!portable_entry(e.name)) continue;
        scalar += (scalar.empty() ? "" : ", ") + std::string(e.name);
      }
      const std::string tail = "; scalar entries: " + scalar;
      ASSERT_GE(text.size(), tail.size()) << text;
      EXPECT_EQ(text.substr(text.size() - tail.size()), tail) << text;
    }
    char tiny[16];
    EXPECT_EQ(kernel_table_describe(t, tiny, sizeof tiny), n);
    EXPECT_EQ(std::strlen(tiny), sizeof tiny - 1);
    EXPECT_EQ(std::strncmp(tiny, line, sizeof tiny - 1), 0);
  }
}

}  // namespace
}  // namespace rls::kernels
