#include "runtime/tensor.h"

#include <gtest/gtest.h>

namespace rls {
namespace {

TEST(TensorView, DenseStridesAndIndexing) {
  float data[2 * 3 * 4];
  for (int i = 0; i < 24; ++i) data[i] = static_cast<float>(i);
  const int64_t dims[] = {2, 3, 4};
  TensorF32 view = TensorF32::dense(data, 3, dims);
  EXPECT_EQ(view.strides[0], 12);
  EXPECT_EQ(view.strides[1], 4);
  EXPECT_EQ(view.strides[2], 1);
  EXPECT_EQ(view.element_count(), 24);
  EXPECT_TRUE(view.is_dense());
  EXPECT_EQ(view.at(1, 2, 3), 23.0f);
  EXPECT_EQ(view.at(1, 0, 2), 14.0f);
}

TEST(TensorView, StridedViewIsNotDense) {
  float data[16] = {};
  const int64_t dims[] = {4, 4};
  TensorF32 view = TensorF32::dense(data, 2, dims);
  view.dims[1] = 2;  // the left half of each row
  EXPECT_FALSE(view.is_dense());
  view.at(3, 1) = 5.0f;
  EXPECT_EQ(data[13], 5.0f);
}

}  // namespace
}  // namespace rls
