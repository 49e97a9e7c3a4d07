// ImageView<T>: a borrowed, strided 2D view of pixels (no ownership).
//
// Coordinate convention for the whole project (see docs/ARCHITECTURE.md): x to the right,
// y down, pixel centres at integer coordinates; pixel (0, 0) covers [-0.5, 0.5]^2. `stride`
// counts elements (not bytes) between the starts of two rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "kernels/check.h"

namespace gestalt {

template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;

  ImageView() = default;
  ImageView(T* d, int w, int h, std::ptrdiff_t s) : data(d), width(w), height(h), stride(s) {}
  ImageView(T* d, int w, int h) : ImageView(d, w, h, w) {}
  // A view of mutable pixels converts to a view of const pixels.
  template <typename U>
  requires std::is_same_v<const U, T> ImageView(
      const ImageView<U>& o)  // NOLINT(google-explicit-constructor)
      : data(o.data), width(o.width), height(o.height), stride(o.stride) {}

  bool empty() const { return width <= 0 || height <= 0; }
  T* Row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  T& operator()(int x, int y) const { return Row(y)[x]; }
};

// Row band [begin, end) of an image: the unit of intra-frame parallelism.
struct RowRange {
  int begin = 0;
  int end = 0;
};

}  // namespace gestalt
