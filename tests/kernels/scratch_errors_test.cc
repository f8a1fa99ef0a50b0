// kernels/scratch_check.h's rule, held against every kernel that takes a caller's scratch: a null
// scratch is kInvalidArgument, a short one kOutOfMemory with both byte counts in the message, and
// the queried size runs. Once the serial GEMM answered kOutOfMemory to a null scratch, and the
// int16 layers kInvalidArgument to a short one.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "kernels/conv2d.h"
#include "kernels/direct_s16.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"

namespace rls::kernels {
namespace {

using Call = std::function<Status(void* scratch, size_t bytes)>;

// Runs `call` with no scratch, half of `need` (the GEMM absorbs up to 63 B short of its query,
// the alignment slack it asks for) and exactly `need` (8-byte aligned, as every kernel accepts).
void expect_rule(const char* what, size_t need, const Call& call) {
  SCOPED_TRACE(what);
  ASSERT_GT(need, 1u);
  Status status = call(nullptr, need);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.message();
  EXPECT_NE(std::strstr(status.message(), "scratch is null, need "), nullptr) << status.message();
  std::vector<uint64_t> scratch(need / 8 + 1);
  status = call(scratch.data(), need / 2);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory) << status.message();
  const std::string want = std::string("scratch has ") + grouped(need / 2).text + " B, need ";
  EXPECT_NE(std::strstr(status.message(), want.c_str()), nullptr) << status.message();
  status = call(scratch.data(), need);
  EXPECT_TRUE(status.ok()) << status.message();
}

TEST(ScratchErrors, GemmBothEntryPoints) {
  GemmShape s;
  s.m = s.n = s.k = 40;
  s.lda = s.ldb = s.ldc = 40;
  std::vector<float> a(1600, 1.0f), b(1600, 1.0f), c(1600);
  const size_t need = f32_gemm_scratch_bytes(s);
  const size_t serial_need = internal::f32_gemm_serial_scratch_bytes(s);
  if (need == 0 || serial_need == 0) GTEST_SKIP() << "this kernel path's GEMM needs no scratch";
  expect_rule("f32_gemm", need, [&](void* p, size_t bytes) {
    return f32_gemm(s, a.data(), b.data(), c.data(), GemmEpilogue{}, p, bytes);
  });
  expect_rule("f32_gemm_serial", serial_need, [&](void* p, size_t bytes) {
    return internal::f32_gemm_serial(s, a.data(), b.data(), c.data(), GemmEpilogue{}, p, bytes);
  });
}

TEST(ScratchErrors, Convolutions) {
  Conv2dShape s;
  s.batch = 2;
  s.in_h = s.in_w = 9;
  s.in_c = 3;
  s.out_c = 5;
  s.kernel_h = s.kernel_w = 3;
  s.stride = 2;
  const size_t in = 2u * 9 * 9 * 3, out = 2u * 4 * 4 * 5, weights = 5u * 27;
  std::vector<float> x(in, 0.5f), y(out), w(weights, 0.25f), gx(in), gw(weights);
  expect_rule("forward", f32_conv2d_forward_scratch_bytes(s), [&](void* p, size_t bytes) {
    return f32_conv2d_forward(s, x.data(), w.data(), nullptr, true, y.data(), p, bytes);
  });
  expect_rule("backward data", f32_conv2d_backward_data_scratch_bytes(s),
              [&](void* p, size_t bytes) {
                return f32_conv2d_backward_data(s, y.data(), w.data(), gx.data(), p, bytes);
              });
  expect_rule(
      "backward filter", f32_conv2d_backward_filter_scratch_bytes(s), [&](void* p, size_t bytes) {
        return f32_conv2d_backward_filter(s, x.data(), y.data(), gw.data(), nullptr, p, bytes);
      });
}

TEST(ScratchErrors, Int16Layers) {
  Conv2dShape s{1, 4, 4, 1, 2, 3, 3, 1, 0};
  std::vector<int16_t> in(16, 3);
  std::vector<int8_t> w(18, 1);
  std::vector<float> scales(2, 1.0f), out(8);
  expect_rule("s16 conv2d", s16_conv2d_direct_scratch_bytes(s), [&](void* p, size_t bytes) {
    return s16_conv2d_direct(s, in.data(), 1.0f, w.data(), scales.data(), nullptr, false,
                             out.data(), p, bytes);
  });
  expect_rule("s16 dense", s16_dense_direct_scratch_bytes(9, 2), [&](void* p, size_t bytes) {
    return s16_dense_direct(1, 9, 2, in.data(), 1.0f, w.data(), scales.data(), nullptr, false,
                            out.data(), p, bytes);
  });
}

}  // namespace
}  // namespace rls::kernels
