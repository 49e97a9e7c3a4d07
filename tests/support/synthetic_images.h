// Synthetic test images drawn with OpenCV: flat images, filled rectangles with exact sub-pixel
// sides, filled polygons, seeded Gaussian noise and seeded scenes of random polygons.
//
// All images are 8-bit single-channel (CV_8UC1) unless stated. Coordinates follow
// kernels/image_view.h: pixel centres at integers, pixel (0, 0) covers [-0.5, 0.5]^2. Every
// generator is deterministic: the same arguments give the same pixels on every run.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "kernels/image_view.h"

namespace gestalt::testing {

// An axis-aligned rectangle [x, x + width] x [y, y + height] in pixel coordinates.
struct RectF {
  double x = 0;
  double y = 0;
  double width = 0;
  double height = 0;
};

cv::Mat FlatImage(cv::Size size, uint8_t grey);

// A filled axis-aligned rectangle. anti_aliased: every pixel gets the exact fraction of its
// area that the rectangle covers (a box-filtered ideal step, so the sides sit exactly at
// `rect`). Otherwise a pixel is foreground when its centre lies inside `rect`, and the sides of
// the drawn image lie on pixel boundaries (see PixelAlignedSides()).
cv::Mat DrawFilledRectangle(cv::Size size, const RectF& rect, uint8_t background,
                            uint8_t foreground, bool anti_aliased);

// The rectangle that the non-anti-aliased DrawFilledRectangle() actually draws: its sides on the
// pixel boundaries around the pixel centres inside `rect`.
RectF PixelAlignedSides(const RectF& rect);

// Fills a polygon with sub-pixel vertices (cv::fillPoly, anti-aliased, 8 fractional bits).
void FillPolygon(cv::Mat& image, const std::vector<cv::Point2d>& vertices, uint8_t value);

// Adds N(0, sigma^2) noise to every pixel (cv::RNG seeded with `seed`), rounded and saturated.
void AddGaussianNoise(cv::Mat& image, double sigma, uint64_t seed);

// A textured scene: `count` random filled triangles and quadrilaterals of random grey levels on
// a grey background, all inside the image shrunk by `margin` px on every side.
cv::Mat RandomPolygonScene(cv::Size size, int count, uint64_t seed, int margin);

// A borrowed view of an 8-bit single-channel image (the kernels' input).
inline ImageView<const uint8_t> ViewOfMat(const cv::Mat& gray) {
  GESTALT_CHECK(gray.type() == CV_8UC1);
  return ImageView<const uint8_t>(gray.ptr<uint8_t>(), gray.cols, gray.rows,
                                  static_cast<std::ptrdiff_t>(gray.step1()));
}

}  // namespace gestalt::testing
