// Non-owning tensor views: a pointer, a shape and row-major strides (in elements). Views never
// allocate; the memory behind them comes from an arena or a mapped file.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls {

template <typename T>
struct TensorView {
  static constexpr int kMaxRank = 4;

  T* data = nullptr;
  int rank = 0;
  int64_t dims[kMaxRank] = {0, 0, 0, 0};
  int64_t strides[kMaxRank] = {0, 0, 0, 0};

  // A dense row-major view of the given dims (rank 1 to 4).
  static TensorView dense(T* data, int rank, const int64_t* dims) {
    TensorView view;
    view.data = data;
    view.rank = rank;
    int64_t stride = 1;
    for (int i = rank - 1; i >= 0; --i) {
      view.dims[i] = dims[i];
      view.strides[i] = stride;
      stride *= dims[i];
    }
    return view;
  }

  int64_t element_count() const {
    int64_t count = rank > 0 ? 1 : 0;
    for (int i = 0; i < rank; ++i)
      count *= dims[i];
    return count;
  }
  T& at(int64_t i0) const { return data[i0 * strides[0]]; }
  T& at(int64_t i0, int64_t i1) const { return data[i0 * strides[0] + i1 * strides[1]]; }
  T& at(int64_t i0, int64_t i1, int64_t i2) const {
    return data[i0 * strides[0] + i1 * strides[1] + i2 * strides[2]];
  }
  T& at(int64_t i0, int64_t i1, int64_t i2, int64_t i3) const {
    return data[i0 * strides[0] + i1 * strides[1] + i2 * strides[2] + i3 * strides[3]];
  }
};

using TensorF32 = TensorView<float>;
using TensorU8 = TensorView<uint8_t>;

}  // namespace rls
