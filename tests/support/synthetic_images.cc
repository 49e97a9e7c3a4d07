#include "tests/support/synthetic_images.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gestalt::testing {
namespace {

// Length of the overlap of pixel i's extent [i - 0.5, i + 0.5] with [lo, hi].
double Overlap(int i, double lo, double hi) {
  const double a = std::max(lo, i - 0.5);
  const double b = std::min(hi, i + 0.5);
  return std::max(0.0, b - a);
}

// cv::fillPoly's fixed-point vertices: 8 fractional bits.
constexpr int kPolyShift = 8;

}  // namespace

cv::Mat FlatImage(cv::Size size, uint8_t grey) { return cv::Mat(size, CV_8UC1, cv::Scalar(grey)); }

cv::Mat DrawFilledRectangle(cv::Size size, const RectF& rect, uint8_t background,
                            uint8_t foreground, bool anti_aliased) {
  cv::Mat image = FlatImage(size, background);
  const double x1 = rect.x + rect.width;
  const double y1 = rect.y + rect.height;
  for (int y = 0; y < size.height; ++y) {
    uint8_t* row = image.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      double cover;
      if (anti_aliased) {
        cover = Overlap(x, rect.x, x1) * Overlap(y, rect.y, y1);
      } else {
        cover = (x >= rect.x && x <= x1 && y >= rect.y && y <= y1) ? 1.0 : 0.0;
      }
      const double v = background + cover * (static_cast<double>(foreground) - background);
      row[x] = cv::saturate_cast<uint8_t>(v);
    }
  }
  return image;
}

RectF PixelAlignedSides(const RectF& rect) {
  const double first_x = std::ceil(rect.x);
  const double last_x = std::floor(rect.x + rect.width);
  const double first_y = std::ceil(rect.y);
  const double last_y = std::floor(rect.y + rect.height);
  return {first_x - 0.5, first_y - 0.5, last_x - first_x + 1.0, last_y - first_y + 1.0};
}

void FillPolygon(cv::Mat& image, const std::vector<cv::Point2d>& vertices, uint8_t value) {
  std::vector<cv::Point> fixed;
  fixed.reserve(vertices.size());
  constexpr double kScale = 1 << kPolyShift;
  for (const cv::Point2d& v : vertices) {
    fixed.emplace_back(static_cast<int>(std::lround(v.x * kScale)),
                       static_cast<int>(std::lround(v.y * kScale)));
  }
  const cv::Point* pts = fixed.data();
  const int n = static_cast<int>(fixed.size());
  cv::fillPoly(image, &pts, &n, 1, cv::Scalar(value), cv::LINE_AA, kPolyShift);
}

void AddGaussianNoise(cv::Mat& image, double sigma, uint64_t seed) {
  cv::Mat noise(image.size(), CV_32FC(image.channels()));
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat sum;
  image.convertTo(sum, CV_32F);
  sum += noise;
  sum.convertTo(image, image.type());  // rounds and saturates
}

cv::Mat RandomPolygonScene(cv::Size size, int count, uint64_t seed, int margin) {
  cv::Mat image = FlatImage(size, 128);
  cv::RNG rng(seed);
  const double lo_x = margin, hi_x = size.width - 1 - margin;
  const double lo_y = margin, hi_y = size.height - 1 - margin;
  for (int k = 0; k < count; ++k) {
    // A random centre and radius; vertices at increasing angles keep the polygon convex.
    const double r = rng.uniform(10.0, 80.0);
    const double cx = rng.uniform(lo_x + r, hi_x - r);
    const double cy = rng.uniform(lo_y + r, hi_y - r);
    const int sides = rng.uniform(3, 5);
    const double start = rng.uniform(0.0, 2.0 * CV_PI);
    std::vector<cv::Point2d> vertices;
    for (int s = 0; s < sides; ++s) {
      const double a = start + 2.0 * CV_PI * (s + rng.uniform(-0.15, 0.15)) / sides;
      vertices.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
    FillPolygon(image, vertices, static_cast<uint8_t>(rng.uniform(0, 256)));
  }
  return image;
}

}  // namespace gestalt::testing
