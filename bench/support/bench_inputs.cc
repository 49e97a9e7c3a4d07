#include "bench/support/bench_inputs.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "kernels/check.h"

namespace gestalt::bench {
namespace {

namespace fs = std::filesystem;

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".pgm" || ext == ".bmp" ||
         ext == ".tif" || ext == ".tiff";
}

// A random point inside the image, `margin` (fraction of the size) away from the border.
cv::Point2f RandomPoint(cv::RNG& rng, cv::Size size, float margin) {
  const float w = static_cast<float>(size.width);
  const float h = static_cast<float>(size.height);
  return {rng.uniform(margin * w, (1.0f - margin) * w),
          rng.uniform(margin * h, (1.0f - margin) * h)};
}

cv::Scalar RandomGrey(cv::RNG& rng) { return cv::Scalar(rng.uniform(0, 256)); }

// Anti-aliased drawing with sub-pixel vertices: cv:: drawing takes fixed-point coordinates
// with kShift fractional bits.
constexpr int kShift = 4;
constexpr float kFixed = 1 << kShift;

cv::Point Fixed(cv::Point2f p) { return {cvRound(p.x * kFixed), cvRound(p.y * kFixed)}; }

void FillPolygon(cv::Mat& img, const std::vector<cv::Point2f>& pts, const cv::Scalar& grey) {
  std::vector<cv::Point> fixed;
  fixed.reserve(pts.size());
  for (const cv::Point2f& p : pts) fixed.push_back(Fixed(p));
  cv::fillConvexPoly(img, fixed, grey, cv::LINE_AA, kShift);
}

// A scene of man-made-looking structure: a shaded background, rotated boxes, convex
// polygons, discs and ellipses (curved edges the line stage must not split into many short
// lines), thin bars (close parallel edges), then sensor-like noise and a slight optical blur.
cv::Mat DrawScene(int width, int height, uint64_t seed) {
  cv::RNG rng(seed);
  const cv::Size size(width, height);
  const float scale = static_cast<float>(std::min(width, height));
  cv::Mat img(size, CV_8UC1);

  // Background: a linear ramp in a random direction plus a vignette-like radial term.
  const float angle = rng.uniform(0.0f, static_cast<float>(CV_2PI));
  const float ux = std::cos(angle), uy = std::sin(angle);
  const float base = rng.uniform(60.0f, 180.0f);
  const float slope = rng.uniform(-60.0f, 60.0f) / scale;
  const float cx = 0.5f * static_cast<float>(width), cy = 0.5f * static_cast<float>(height);
  for (int y = 0; y < height; ++y) {
    uint8_t* row = img.ptr<uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      const float dx = static_cast<float>(x) - cx, dy = static_cast<float>(y) - cy;
      const float r2 = (dx * dx + dy * dy) / (scale * scale);
      const float v = base + slope * (dx * ux + dy * uy) - 40.0f * r2;
      row[x] = cv::saturate_cast<uint8_t>(v);
    }
  }

  // Rotated boxes, some with a shaded (two-tone) face.
  for (int i = 0; i < 12; ++i) {
    const cv::RotatedRect box(
        RandomPoint(rng, size, 0.05f),
        cv::Size2f(rng.uniform(0.05f, 0.35f) * scale, rng.uniform(0.05f, 0.35f) * scale),
        rng.uniform(0.0f, 90.0f));
    std::vector<cv::Point2f> corners(4);
    box.points(corners.data());
    FillPolygon(img, corners, RandomGrey(rng));
    if (rng.uniform(0, 2) == 0) {
      cv::RotatedRect inner = box;
      inner.size.width *= 0.5f;
      inner.size.height *= 0.5f;
      inner.points(corners.data());
      FillPolygon(img, corners, RandomGrey(rng));
    }
  }
  // Convex polygons (3 to 7 vertices around a centre).
  for (int i = 0; i < 8; ++i) {
    const cv::Point2f c = RandomPoint(rng, size, 0.1f);
    const float radius = rng.uniform(0.04f, 0.15f) * scale;
    const int n = rng.uniform(3, 8);
    const float phase = rng.uniform(0.0f, static_cast<float>(CV_2PI));
    std::vector<cv::Point2f> pts;
    for (int k = 0; k < n; ++k) {
      const float a =
          phase + static_cast<float>(CV_2PI) * static_cast<float>(k) / static_cast<float>(n);
      pts.emplace_back(c.x + radius * std::cos(a), c.y + radius * std::sin(a));
    }
    FillPolygon(img, pts, RandomGrey(rng));
  }
  // Discs and ellipses.
  for (int i = 0; i < 6; ++i) {
    const cv::Point2f c = RandomPoint(rng, size, 0.1f);
    const cv::Size axes(cvRound(rng.uniform(0.02f, 0.12f) * scale * kFixed),
                        cvRound(rng.uniform(0.02f, 0.12f) * scale * kFixed));
    cv::ellipse(img, Fixed(c), axes, rng.uniform(0.0, 180.0), 0, 360, RandomGrey(rng), cv::FILLED,
                cv::LINE_AA, kShift);
  }
  // Thin bars: pairs of close parallel edges.
  for (int i = 0; i < 10; ++i) {
    const cv::Point2f a = RandomPoint(rng, size, 0.02f);
    const cv::Point2f b = RandomPoint(rng, size, 0.02f);
    cv::line(img, Fixed(a), Fixed(b), RandomGrey(rng), rng.uniform(1, 4), cv::LINE_AA, kShift);
  }

  // Slight blur (a real lens), then seeded Gaussian noise of sigma 3 grey levels.
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  cv::Mat noise(size, CV_16SC1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 3.0);
  cv::Mat sum;
  img.convertTo(sum, CV_16SC1);
  sum += noise;
  sum.convertTo(img, CV_8UC1);
  return img;
}

}  // namespace

std::vector<cv::Mat> SyntheticScenes(int width, int height, int count) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(DrawScene(width, height, kSyntheticSeed + static_cast<uint64_t>(i)));
  }
  return out;
}

std::vector<fs::path> PhotoPaths() {
  fs::path source;
  if (const char* env = std::getenv("GESTALT_BENCH_IMAGE"); env != nullptr && *env != '\0') {
    source = env;
  } else {
    source =
        fs::path(GESTALT_BENCH_SOURCE_DIR) / ".." / "shared" / "data" / "york_urban" / "images";
  }
  std::vector<fs::path> paths;
  std::error_code ec;
  if (fs::is_directory(source, ec)) {
    for (const auto& entry : fs::directory_iterator(source, ec)) {
      if (entry.is_regular_file(ec) && IsImageFile(entry.path())) paths.push_back(entry.path());
    }
  } else if (fs::is_regular_file(source, ec)) {
    paths.push_back(source);
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

std::vector<cv::Mat> Photos(int width, int height, int count) {
  const std::vector<fs::path> paths = PhotoPaths();
  std::vector<cv::Mat> out;
  if (paths.empty() || count <= 0) return out;
  const std::size_t n = std::min(paths.size(), static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < n; ++i) {
    const fs::path& p = paths[i * paths.size() / n];
    const cv::Mat gray = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) continue;
    const bool shrink = gray.cols > width || gray.rows > height;
    cv::Mat sized;
    cv::resize(gray, sized, cv::Size(width, height), 0, 0,
               shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    out.push_back(std::move(sized));
  }
  return out;
}

std::vector<InputSet> InputSets(int width, int height) {
  std::vector<InputSet> sets;
  sets.push_back({"synthetic", SyntheticScenes(width, height, kRotation)});
  std::vector<cv::Mat> photos = Photos(width, height, kRotation);
  if (!photos.empty()) sets.push_back({"photo", std::move(photos)});
  return sets;
}

std::string SizeName(ImageSize size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

ImageView<const uint8_t> GreyView(const cv::Mat& gray) {
  GESTALT_CHECK(gray.type() == CV_8UC1);
  return {gray.ptr<uint8_t>(), gray.cols, gray.rows, static_cast<std::ptrdiff_t>(gray.step1())};
}

}  // namespace gestalt::bench
