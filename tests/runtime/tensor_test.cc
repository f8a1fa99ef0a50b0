#include "runtime/tensor.h"

#include <gtest/gtest.h>

namespace rls {
namespace {

TEST(TensorView, DenseStridesAndIndexing) {
  float data[2 * 3 * 4];
  for (int i = 0; i < 24; ++i)
    data[i] = static_cast<float>(i);
  const int64_t dims[] = {2, 3, 4};
  TensorF32 view = TensorF32::dense(data, 3, dims);
  EXPECT_EQ(view.strides[0], 12);
  EXPECT_EQ(view.strides[1], 4);
  EXPECT_EQ(view.strides[2], 1);
  EXPECT_EQ(view.element_count(), 24);
  // Dense: every element at its row-major offset, the whole buffer covered in order.
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k)
        EXPECT_EQ(&view.at(i, j, k), &data[i * 12 + j * 4 + k]);
  EXPECT_EQ(view.at(1, 2, 3), 23.0f);
  EXPECT_EQ(view.at(1, 0, 2), 14.0f);
}

TEST(TensorView, StridedViewIsNotDense) {
  float data[16] = {};
  const int64_t dims[] = {4, 4};
  TensorF32 view = TensorF32::dense(data, 2, dims);
  view.dims[1] = 2;  // the left half of each row
  // Not dense: its 8 elements keep the row stride of 4, so they are not the buffer's first 8.
  EXPECT_EQ(view.element_count(), 8);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j)
      EXPECT_EQ(&view.at(i, j), &data[i * 4 + j]);
  view.at(3, 1) = 5.0f;
  EXPECT_EQ(data[13], 5.0f);
}

}  // namespace
}  // namespace rls
