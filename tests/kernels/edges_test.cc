// Tests of the edge kernels (kernels/edges.h) on synthetic images: gradient scale, band
// independence, non-maximum suppression, the automatic threshold rule, hysteresis linking.
#include "kernels/edges.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::DrawFilledRectangle;
using testing::FlatImage;
using testing::RandomPolygonScene;
using testing::RectF;
using testing::ViewOfMat;

// The edge kernels run in order over the whole image, as one band.
struct EdgeRun {
  EdgeScratch scratch;
  MaximaStats stats;
  HysteresisThresholds thresholds;
  EdgelChains chains;
};

void ComputeGradient(const cv::Mat& gray, EdgeScratch& scratch) {
  scratch.Reserve(gray.cols, gray.rows);
  std::vector<int16_t> tmp(2 * static_cast<std::size_t>(gray.cols));
  ComputeGradientRows(ViewOfMat(gray), {0, gray.rows}, scratch, tmp);
}

EdgeRun DetectEdges(const cv::Mat& gray, const EdgeOptions& options = {}) {
  EdgeRun run;
  ComputeGradient(gray, run.scratch);
  run.stats = SuppressNonMaximaRows({0, gray.rows}, options, run.scratch);
  run.thresholds = ComputeThresholds(run.stats, options);
  const std::size_t pixels = static_cast<std::size_t>(gray.cols) * gray.rows;
  run.chains.Reserve(pixels, pixels / 3 + 1);
  LinkEdges(run.thresholds, options, run.scratch, run.chains);
  return run;
}

TEST(ComputeGradientRows, FlatImageHasZeroGradient) {
  const cv::Mat image = FlatImage({64, 48}, 77);
  EdgeScratch scratch;
  ComputeGradient(image, scratch);
  EXPECT_TRUE(std::all_of(scratch.gx.begin(), scratch.gx.end(), [](int16_t v) { return v == 0; }));
  EXPECT_TRUE(std::all_of(scratch.gy.begin(), scratch.gy.end(), [](int16_t v) { return v == 0; }));
  EXPECT_TRUE(
      std::all_of(scratch.mag.begin(), scratch.mag.end(), [](uint16_t v) { return v == 0; }));
}

TEST(ComputeGradientRows, StepEdgeMagnitudeIsScaleTimesContrast) {
  // Dark left half, bright right half: the step lies between columns 31 and 32.
  constexpr int kContrast = 100;
  cv::Mat image = FlatImage({64, 48}, 50);
  image.colRange(32, 64).setTo(50 + kContrast);
  EdgeScratch scratch;
  ComputeGradient(image, scratch);
  const int w = image.cols;
  for (int y = kGradientBorder; y < image.rows - kGradientBorder; ++y) {
    for (const int x : {31, 32}) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      EXPECT_EQ(scratch.gx[i], kGradientScale * kContrast) << "x " << x << " y " << y;
      EXPECT_EQ(scratch.gy[i], 0);
      EXPECT_EQ(scratch.mag[i], kGradientScale * kContrast);
    }
    // Outside the operator's 5-pixel support the gradient is zero.
    EXPECT_EQ(scratch.mag[static_cast<std::size_t>(y) * w + 28], 0);
    EXPECT_EQ(scratch.mag[static_cast<std::size_t>(y) * w + 35], 0);
  }
}

TEST(ComputeGradientRows, BandsEqualWholeImage) {
  const cv::Mat image = RandomPolygonScene({160, 100}, 12, /*seed=*/7, /*margin=*/0);
  EdgeScratch whole;
  ComputeGradient(image, whole);
  // Odd-sized bands, each with its own temporary, computed in reverse order.
  constexpr int kRows = 7;
  EdgeScratch banded;
  banded.Reserve(image.cols, image.rows);
  std::vector<int16_t> tmp(2 * static_cast<std::size_t>(image.cols));
  for (int begin = (image.rows - 1) / kRows * kRows; begin >= 0; begin -= kRows) {
    ComputeGradientRows(ViewOfMat(image), {begin, std::min(image.rows, begin + kRows)}, banded,
                        tmp);
  }
  EXPECT_EQ(banded.gx, whole.gx);
  EXPECT_EQ(banded.gy, whole.gy);
  EXPECT_EQ(banded.mag, whole.mag);
}

TEST(SuppressNonMaximaRows, FlatImageHasNoMaxima) {
  const cv::Mat image = FlatImage({64, 48}, 200);
  EdgeScratch scratch;
  ComputeGradient(image, scratch);
  const MaximaStats stats = SuppressNonMaximaRows({0, image.rows}, {}, scratch);
  EXPECT_EQ(stats.count, 0u);
  EXPECT_EQ(stats.sum, 0u);
}

TEST(SuppressNonMaximaRows, StepEdgeKeepsOnePixelPerRow) {
  // The two equal magnitudes on either side of an ideal step form a plateau: one is kept.
  constexpr int kContrast = 40;
  cv::Mat image = FlatImage({64, 48}, 100);
  image.colRange(32, 64).setTo(100 + kContrast);
  EdgeScratch scratch;
  ComputeGradient(image, scratch);
  const MaximaStats stats = SuppressNonMaximaRows({0, image.rows}, {}, scratch);
  const uint64_t rows_with_gradient = image.rows - 2 * kGradientBorder;
  EXPECT_EQ(stats.count, rows_with_gradient);
  EXPECT_EQ(stats.sum, rows_with_gradient * kGradientScale * kContrast);
}

TEST(SuppressNonMaximaRows, BandStatisticsAddUpToWholeImage) {
  const cv::Mat image = RandomPolygonScene({160, 100}, 12, /*seed=*/11, /*margin=*/0);
  EdgeScratch scratch;
  ComputeGradient(image, scratch);
  const MaximaStats whole = SuppressNonMaximaRows({0, image.rows}, {}, scratch);
  const std::vector<uint8_t> whole_state = scratch.state;
  MaximaStats pooled;
  for (int begin = 0; begin < image.rows; begin += 9) {
    pooled.Add(SuppressNonMaximaRows({begin, std::min(image.rows, begin + 9)}, {}, scratch));
  }
  EXPECT_GT(whole.count, 0u);
  EXPECT_EQ(pooled.count, whole.count);
  EXPECT_EQ(pooled.sum, whole.sum);
  EXPECT_EQ(scratch.state, whole_state);
}

// Options with every threshold field set, so these tests state the rule, not today's tuning.
EdgeOptions ThresholdOptions(float high_factor, float low_ratio, float min_high_grey,
                             float min_magnitude_grey, float noise_sigmas = 5.0f) {
  EdgeOptions o;
  o.high_factor = high_factor;
  o.low_ratio = low_ratio;
  o.min_high_grey = min_high_grey;
  o.min_magnitude_grey = min_magnitude_grey;
  o.noise_sigmas = noise_sigmas;
  return o;
}

// The rule of reference 2.1 with our floors (kernels/edges.h), in doubles: high = high_factor x
// mean of the maxima, at least min_high_grey steps; low = low_ratio x high, at least
// min_magnitude_grey steps and at most high; both rounded up to magnitude units. For stats
// without a magnitude sample (empty histogram) the noise floor is zero.
HysteresisThresholds ExpectedThresholds(const MaximaStats& stats, const EdgeOptions& o) {
  const double mean =
      stats.count == 0 ? 0.0 : static_cast<double>(stats.sum) / static_cast<double>(stats.count);
  const double high = std::max(o.high_factor * mean, o.min_high_grey * double{kGradientScale});
  const double low = std::max(o.low_ratio * high, o.min_magnitude_grey * double{kGradientScale});
  const double high_units = std::min(65535.0, std::ceil(high));
  return {static_cast<uint16_t>(high_units),
          static_cast<uint16_t>(std::min(high_units, std::ceil(low)))};
}

TEST(ComputeThresholds, HighIsFactorTimesMeanOfMaxima) {
  const EdgeOptions options = ThresholdOptions(1.5f, 0.25f, 4.0f, 1.0f);
  // Mean magnitude 1000.5, far above the floor of 4 x kGradientScale = 192.
  const HysteresisThresholds t = ComputeThresholds({.sum = 2001, .count = 2}, options);
  EXPECT_EQ(t.high, 1501);  // ceil(1.5 x 1000.5)
  EXPECT_EQ(t.low, 376);    // ceil(0.25 x 1500.75)
}

TEST(ComputeThresholds, FloorsApplyToLowContrastAndEmptyImages) {
  const EdgeOptions options = ThresholdOptions(1.0f, 0.1f, 4.0f, 1.0f);
  for (const MaximaStats& stats : {MaximaStats{}, MaximaStats{.sum = 300, .count = 3}}) {
    const HysteresisThresholds t = ComputeThresholds(stats, options);
    EXPECT_EQ(t.high, 4 * kGradientScale) << "count " << stats.count;
    // 0.1 x high (19.2) is below the magnitude floor of one grey level.
    EXPECT_EQ(t.low, 1 * kGradientScale) << "count " << stats.count;
  }
}

TEST(ComputeThresholds, LowNeverExceedsHigh) {
  // The low floor (10 grey levels = 480) lies above the high threshold (100).
  const EdgeOptions options = ThresholdOptions(1.0f, 0.5f, 0.0f, 10.0f);
  const HysteresisThresholds t = ComputeThresholds({.sum = 100, .count = 1}, options);
  EXPECT_EQ(t.high, 100);
  EXPECT_EQ(t.low, 100);
}

TEST(ComputeThresholds, SaturatesAtTheLargestMagnitude) {
  const EdgeOptions options = ThresholdOptions(100.0f, 0.5f, 4.0f, 1.0f);
  const HysteresisThresholds t = ComputeThresholds({.sum = 60000, .count = 1}, options);
  EXPECT_EQ(t.high, 65535);
  EXPECT_EQ(t.low, 65535);
}

TEST(ComputeThresholds, NoiseFloorIsSigmasTimesTheQuartileEstimate) {
  // Every sampled magnitude in one bin: the lower quartile lies in that bin, and the noise sigma
  // of a gradient component is quartile / 0.7585 (Rayleigh), so the floor lies between the
  // bin's edges scaled alike. The mean of the maxima and the grey floor are far below it.
  constexpr int kBin = 30;
  constexpr double kRayleighQuartile = 0.7585276164409185;
  MaximaStats stats{.sum = 100, .count = 1};
  stats.histogram[kBin] = 1000;
  for (const float sigmas : {3.0f, 5.0f}) {
    const EdgeOptions o = ThresholdOptions(1.0f, 0.5f, 1.0f, 1.0f, sigmas);
    const HysteresisThresholds t = ComputeThresholds(stats, o);
    EXPECT_GE(t.high, std::floor(sigmas * kBin * kNoiseBinWidth / kRayleighQuartile)) << sigmas;
    EXPECT_LE(t.high, std::ceil(sigmas * (kBin + 1) * kNoiseBinWidth / kRayleighQuartile))
        << sigmas;
    EXPECT_NEAR(t.low, 0.5 * t.high, 1.0) << sigmas;  // low_ratio x high, both rounded up
  }
  // noise_sigmas = 0 turns the floor off.
  EXPECT_EQ(ComputeThresholds(stats, ThresholdOptions(1.0f, 0.5f, 1.0f, 1.0f, 0.0f)).high, 100);
}

TEST(ComputeThresholds, FollowsTheRuleOverASweep) {
  const MaximaStats stats_cases[] = {
      {}, {.sum = 1, .count = 1}, {.sum = 12345, .count = 17}, {.sum = 9000000, .count = 3000}};
  for (const float high_factor : {0.5f, 0.7f, 1.0f, 2.0f}) {
    for (const float low_ratio : {0.1f, 0.5f, 1.0f}) {
      for (const float min_high_grey : {0.0f, 4.0f, 20.0f}) {
        for (const float min_magnitude_grey : {0.0f, 1.0f, 30.0f}) {
          const EdgeOptions o =
              ThresholdOptions(high_factor, low_ratio, min_high_grey, min_magnitude_grey);
          for (const MaximaStats& stats : stats_cases) {
            const HysteresisThresholds got = ComputeThresholds(stats, o);
            const HysteresisThresholds want = ExpectedThresholds(stats, o);
            ASSERT_EQ(got.high, want.high)
                << high_factor << " " << low_ratio << " " << min_high_grey << " "
                << min_magnitude_grey << " " << stats.sum << "/" << stats.count;
            ASSERT_EQ(got.low, want.low)
                << high_factor << " " << low_ratio << " " << min_high_grey << " "
                << min_magnitude_grey << " " << stats.sum << "/" << stats.count;
            ASSERT_LE(got.low, got.high);
          }
        }
      }
    }
  }
}

TEST(LinkEdges, FlatImageGivesNoChains) {
  const EdgeRun run = DetectEdges(FlatImage({640, 480}, 128));
  EXPECT_EQ(run.stats.count, 0u);
  EXPECT_EQ(run.chains.ChainCount(), 0u);
  EXPECT_TRUE(run.chains.x.empty());
}

// Distance of (x, y) from the boundary of the axis-aligned rectangle r.
double DistanceToBoundary(const RectF& r, double x, double y) {
  const double x1 = r.x + r.width, y1 = r.y + r.height;
  const double dx = std::max({r.x - x, 0.0, x - x1});
  const double dy = std::max({r.y - y, 0.0, y - y1});
  if (dx > 0 || dy > 0) return std::hypot(dx, dy);
  return std::min({x - r.x, x1 - x, y - r.y, y1 - y});
}

TEST(LinkEdges, RectangleEdgelsLieOnItsSides) {
  // An area-sampled rectangle: its sides are exactly at `rect`.
  const RectF rect{100.3, 80.7, 200.0, 120.0};
  const cv::Mat image = DrawFilledRectangle({640, 480}, rect, 60, 190, /*anti_aliased=*/true);
  const EdgeRun run = DetectEdges(image);
  ASSERT_GT(run.chains.ChainCount(), 0u);
  // Sub-pixel edgels of a clean step sit within a tenth of a pixel of it (parabola-vertex bias
  // on a box-filtered step); near a corner the 5x5 operator sees both sides, so edgels within
  // kCornerZonePx of a corner are only required to be near the outline.
  constexpr double kSideTolerancePx = 0.1;
  constexpr double kCornerZonePx = 4.0;
  constexpr double kCornerTolerancePx = 1.5;
  const double corners[4][2] = {{rect.x, rect.y},
                                {rect.x + rect.width, rect.y},
                                {rect.x, rect.y + rect.height},
                                {rect.x + rect.width, rect.y + rect.height}};
  std::size_t on_sides = 0;
  for (std::size_t i = 0; i < run.chains.x.size(); ++i) {
    const double x = run.chains.x[i], y = run.chains.y[i];
    double to_corner = 1e9;
    for (const auto& c : corners) to_corner = std::min(to_corner, std::hypot(x - c[0], y - c[1]));
    const double d = DistanceToBoundary(rect, x, y);
    if (to_corner > kCornerZonePx) {
      EXPECT_LE(d, kSideTolerancePx) << "edgel " << i << " at (" << x << ", " << y << ")";
      ++on_sides;
    } else {
      EXPECT_LE(d, kCornerTolerancePx) << "edgel " << i << " at (" << x << ", " << y << ")";
    }
  }
  // One edgel per pixel of outline, less the corner zones.
  const double perimeter = 2 * (rect.width + rect.height);
  EXPECT_GE(static_cast<double>(on_sides), perimeter - 8 * kCornerZonePx - 8);
}

TEST(LinkEdges, ChainsHaveAtLeastMinEdgels) {
  EdgeOptions options;
  options.min_chain_edgels = 5;
  const EdgeRun run = DetectEdges(RandomPolygonScene({320, 240}, 20, /*seed=*/3, 0), options);
  ASSERT_GT(run.chains.ChainCount(), 0u);
  for (std::size_t c = 0; c < run.chains.ChainCount(); ++c) {
    EXPECT_GE(run.chains.chain_end[c] - run.chains.ChainBegin(c), 5u) << "chain " << c;
  }
  EXPECT_EQ(run.chains.chain_end.back(), run.chains.x.size());
  EXPECT_EQ(run.chains.x.size(), run.chains.y.size());
}

TEST(LinkEdges, WeakEdgeIsKeptOnlyWhenConnectedToAStrongOne) {
  // A top band (rows < 60) over a background of 100, with a contrast that falls smoothly along
  // the edge y = 59.5 from 60 (x < 200) to 6 (x >= 300): one continuous edge, strong at its
  // left and faint for the rest. (A sudden change of contrast would make a T-junction, where
  // non-maximum suppression cuts the faint edge off.) A second faint step (rows >= 420,
  // 300 <= x < 400) touches nothing strong.
  constexpr int kStrong = 60;
  constexpr int kWeak = 6;
  cv::Mat image = FlatImage({640, 480}, 100);
  for (int x = 0; x < image.cols; ++x) {
    const double t = std::clamp((x - 200) / 100.0, 0.0, 1.0);
    const double contrast = kStrong + t * (kWeak - kStrong);
    image.col(x).rowRange(0, 60).setTo(cv::Scalar(std::round(100 + contrast)));
  }
  image(cv::Rect(300, 420, 100, 60)).setTo(100 + kWeak);
  // Reference 2.1's thresholds (high = mean of the maxima, low = high / 10).
  const EdgeOptions options = ThresholdOptions(1.0f, 0.1f, 4.0f, 1.0f);
  const EdgeRun run = DetectEdges(image, options);
  // The test needs the faint edges between the two thresholds.
  ASSERT_LT(kWeak * kGradientScale, run.thresholds.high);
  ASSERT_GE(kWeak * kGradientScale, run.thresholds.low);

  std::size_t weak_connected = 0, weak_isolated = 0;
  for (std::size_t i = 0; i < run.chains.x.size(); ++i) {
    const float x = run.chains.x[i], y = run.chains.y[i];
    if (x > 300 && x < 630 && std::abs(y - 59.5f) < 1.0f) ++weak_connected;
    if (y > 400) ++weak_isolated;
  }
  // All of the faint part up to the image border is linked; none of the isolated step.
  EXPECT_GE(weak_connected, 320u);
  EXPECT_EQ(weak_isolated, 0u);
}

}  // namespace
}  // namespace gestalt
