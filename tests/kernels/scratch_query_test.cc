// Scratch queries must bound every smaller shape: a caller sizes one buffer for a shape and then
// runs sub-shapes in it (a convolution's last, shorter chunk). A non-monotonic query once made the
// 15x15 potential network's last minibatch (7 frames) fail in conv1's backward filter.
#include <gtest/gtest.h>

#include <vector>

#include "kernels/conv2d.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"
#include "kernels/kernel_path.h"
#include "models/layer_table.h"  // header only: Table I's shapes
#include "runtime/rng.h"

namespace rls::kernels {
namespace {

TEST(ScratchQuery, GemmScratchIsMonotonicInEveryDimension) {
  Rng rng(5, 9);
  for (int trial = 0; trial < 3000; ++trial) {
    GemmShape big;
    big.m = 1 + static_cast<int>(rng.uniform_below(300));
    big.n = 1 + static_cast<int>(rng.uniform_below(700));
    big.k = 1 + static_cast<int>(rng.uniform_below(4000));
    big.trans_a = rng.uniform_below(2) == 1;
    big.trans_b = rng.uniform_below(2) == 1;
    GemmShape small = big;
    small.m = 1 + static_cast<int>(rng.uniform_below(static_cast<uint32_t>(big.m)));
    small.n = 1 + static_cast<int>(rng.uniform_below(static_cast<uint32_t>(big.n)));
    small.k = 1 + static_cast<int>(rng.uniform_below(static_cast<uint32_t>(big.k)));
    ASSERT_LE(internal::f32_gemm_serial_scratch_bytes(small),
              internal::f32_gemm_serial_scratch_bytes(big))
        << "big " << big.m << "x" << big.n << "x" << big.k << ", small " << small.m << "x"
        << small.n << "x" << small.k;
  }
}

// Every batch size of the three DQN layers runs in exactly the scratch its query asks for.
TEST(ScratchQuery, ConvolutionsRunInTheirQueriedScratchForEveryBatch) {
  for (int layer = 0; layer < models::layers::kConvCount; ++layer) {
    for (int batch = 1; batch <= 33; ++batch) {
      const Conv2dShape s = models::layers::conv_shape(layer, batch, 1);
      const size_t in = static_cast<size_t>(batch) * s.in_h * s.in_w * s.in_c;
      const size_t out = static_cast<size_t>(batch) * s.out_h() * s.out_w() * s.out_c;
      const size_t weights = static_cast<size_t>(s.out_c) * s.patch();
      std::vector<float> x(in, 0.5f), y(out, 0.25f), w(weights, 0.01f), b(s.out_c, 0.1f);
      std::vector<float> dx(in), dw(weights), db(s.out_c);
      std::vector<unsigned char> scratch(f32_conv2d_forward_scratch_bytes(s));
      Status status = f32_conv2d_forward(s, x.data(), w.data(), b.data(), true, y.data(),
                                         scratch.data(), scratch.size());
      ASSERT_TRUE(status.ok()) << "forward batch " << batch << ": " << status.message();
      scratch.assign(f32_conv2d_backward_data_scratch_bytes(s), 0);
      status = f32_conv2d_backward_data(s, y.data(), w.data(), dx.data(), scratch.data(),
                                        scratch.size());
      ASSERT_TRUE(status.ok()) << "backward data batch " << batch << ": " << status.message();
      scratch.assign(f32_conv2d_backward_filter_scratch_bytes(s), 0);
      status = f32_conv2d_backward_filter(s, x.data(), y.data(), dw.data(), db.data(),
                                          scratch.data(), scratch.size());
      ASSERT_TRUE(status.ok()) << "backward filter batch " << batch << ": " << status.message();
    }
  }
}

}  // namespace
}  // namespace rls::kernels
