// Tests of the low-level stage (engine/low_level.h) run serially: option validation, and the
// properties of its output on synthetic images -- nothing on a flat image, the four sides of a
// drawn rectangle, few lines in pure noise, exact following of an integer translation, and
// frames that are reused across images and sizes.
#include "engine/low_level.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "tests/support/line_records.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::AddGaussianNoise;
using testing::DrawFilledRectangle;
using testing::FlatImage;
using testing::LineRecord;
using testing::RandomPolygonScene;
using testing::RecordsOf;
using testing::RectF;
using testing::ViewOfMat;

const cv::Size kVga(640, 480);

LowLevelFrame Detect(const cv::Mat& gray, const LowLevelOptions& options = {}) {
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(gray), options, frame);
  return frame;
}

// --- LowLevelOptions::Validate ---

TEST(LowLevelOptions, DefaultsAreValid) { EXPECT_TRUE(LowLevelOptions{}.Validate().ok()); }

struct BadOption {
  std::string field;  // named in the error message
  std::function<void(LowLevelOptions&)> set;
};

void PrintTo(const BadOption& b, std::ostream* os) { *os << b.field; }

class LowLevelOptionsBad : public ::testing::TestWithParam<BadOption> {};

TEST_P(LowLevelOptionsBad, ValidateRejectsAndNamesTheField) {
  LowLevelOptions options;
  GetParam().set(options);
  const Status s = options.Validate();
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(GetParam().field), std::string::npos) << s.message();
}

INSTANTIATE_TEST_SUITE_P(
    LowLevelOptions, LowLevelOptionsBad,
    ::testing::Values(
        BadOption{"high_factor", [](LowLevelOptions& o) { o.edges.high_factor = 0; }},
        BadOption{"high_factor", [](LowLevelOptions& o) { o.edges.high_factor = NAN; }},
        BadOption{"low_ratio", [](LowLevelOptions& o) { o.edges.low_ratio = 0; }},
        BadOption{"low_ratio", [](LowLevelOptions& o) { o.edges.low_ratio = 1.5f; }},
        BadOption{"min_high_grey", [](LowLevelOptions& o) { o.edges.min_high_grey = -1; }},
        BadOption{"noise_sigmas", [](LowLevelOptions& o) { o.edges.noise_sigmas = -1; }},
        BadOption{"noise_sigmas", [](LowLevelOptions& o) { o.edges.noise_sigmas = NAN; }},
        BadOption{"min_magnitude_grey",
                  [](LowLevelOptions& o) { o.edges.min_magnitude_grey = -0.5f; }},
        BadOption{"min_chain_edgels", [](LowLevelOptions& o) { o.edges.min_chain_edgels = 1; }},
        BadOption{"split_tolerance_px", [](LowLevelOptions& o) { o.lines.split_tolerance_px = 0; }},
        BadOption{"split_tolerance_px",
                  [](LowLevelOptions& o) { o.lines.split_tolerance_px = NAN; }},
        BadOption{"min_edgels", [](LowLevelOptions& o) { o.lines.min_edgels = 1; }},
        BadOption{"min_length_px", [](LowLevelOptions& o) { o.lines.min_length_px = -1; }}));

TEST(LowLevelOptions, BoundaryValuesAreValid) {
  LowLevelOptions options;
  options.edges.low_ratio = 1.0f;
  options.edges.min_high_grey = 0;
  options.edges.min_magnitude_grey = 0;
  options.edges.noise_sigmas = 0;
  options.edges.min_chain_edgels = 2;
  options.lines.min_edgels = 2;
  options.lines.min_length_px = 0;
  EXPECT_TRUE(options.Validate().ok());
}

// --- RunLowLevelSerial ---

TEST(RunLowLevelSerial, FlatImageGivesNoEdgesAndNoLines) {
  for (const int grey : {0, 128, 255}) {
    const LowLevelFrame frame = Detect(FlatImage(kVga, static_cast<uint8_t>(grey)));
    const LowLevelSummary& s = frame.summary();
    EXPECT_EQ(s.width, kVga.width);
    EXPECT_EQ(s.height, kVga.height);
    EXPECT_EQ(s.maxima, 0u) << "grey " << grey;
    EXPECT_EQ(s.edgels, 0u);
    EXPECT_EQ(s.segments, 0u);
    EXPECT_EQ(s.lines, 0u);
    EXPECT_EQ(frame.lines().Size(), 0u);
    EXPECT_EQ(frame.segments().Size(), 0u);
  }
}

TEST(RunLowLevelSerial, ImagesSmallerThanTheOperatorGiveNoLines) {
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(1, 7), cv::Size(7, 1), cv::Size(5, 5)}) {
    cv::Mat image = FlatImage(size, 0);
    image.at<uint8_t>(size.height / 2, size.width / 2) = 255;
    const LowLevelFrame frame = Detect(image);
    EXPECT_EQ(frame.summary().lines, 0u) << size;
    EXPECT_EQ(frame.lines().Size(), 0u) << size;
  }
}

// Distance from (x, y) to the infinite line through a and b.
double DistanceToLine(double ax, double ay, double bx, double by, double x, double y) {
  const double dx = bx - ax, dy = by - ay;
  return std::abs((x - ax) * dy - (y - ay) * dx) / std::hypot(dx, dy);
}

struct Side {
  double ax, ay, bx, by;  // end points: the rectangle's corners
};

// A detected line matches a side when both its end points lie within this distance of the
// side's line (the accuracy the detector promises on a clean step edge).
constexpr double kSideTolerancePx = 0.5;
// The operator's 5x5 support rounds each corner, so a line may stop this far short of the
// corner along its side (and never runs more than kSideTolerancePx past it).
constexpr double kCornerShortfallPx = 3.0;

class RectangleTest : public ::testing::TestWithParam<bool> {};

TEST_P(RectangleTest, GivesFourLinesOnItsSides) {
  const bool anti_aliased = GetParam();
  const RectF drawn{120.3, 90.7, 200.0, 120.0};
  const cv::Mat image = DrawFilledRectangle(kVga, drawn, 50, 200, anti_aliased);
  // Area sampling puts the sides exactly at `drawn`; centre sampling on pixel boundaries.
  const RectF r = anti_aliased ? drawn : testing::PixelAlignedSides(drawn);
  const double x0 = r.x, y0 = r.y, x1 = r.x + r.width, y1 = r.y + r.height;
  const Side sides[4] = {{x0, y0, x1, y0}, {x1, y0, x1, y1}, {x1, y1, x0, y1}, {x0, y1, x0, y0}};

  const LowLevelFrame frame = Detect(image);
  const std::vector<LineRecord> lines = RecordsOf(frame.lines());
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(frame.summary().lines, 4u);
  int matched[4] = {0, 0, 0, 0};
  for (const LineRecord& l : lines) {
    SCOPED_TRACE(::testing::PrintToString(l));
    int side = -1;
    for (int k = 0; k < 4; ++k) {
      const Side& s = sides[k];
      if (DistanceToLine(s.ax, s.ay, s.bx, s.by, l.x1, l.y1) <= kSideTolerancePx &&
          DistanceToLine(s.ax, s.ay, s.bx, s.by, l.x2, l.y2) <= kSideTolerancePx) {
        side = k;
      }
    }
    ASSERT_GE(side, 0) << "line is on no side of the rectangle";
    ++matched[side];
    // Coverage: the line's extent along its side, as arc length from the side's start.
    const Side& s = sides[side];
    const double len = std::hypot(s.bx - s.ax, s.by - s.ay);
    const double ux = (s.bx - s.ax) / len, uy = (s.by - s.ay) / len;
    const double t1 = (l.x1 - s.ax) * ux + (l.y1 - s.ay) * uy;
    const double t2 = (l.x2 - s.ax) * ux + (l.y2 - s.ay) * uy;
    EXPECT_LE(std::min(t1, t2), kCornerShortfallPx);
    EXPECT_GE(std::min(t1, t2), -kSideTolerancePx);
    EXPECT_GE(std::max(t1, t2), len - kCornerShortfallPx);
    EXPECT_LE(std::max(t1, t2), len + kSideTolerancePx);
    EXPECT_NEAR(l.length, std::abs(t2 - t1), 0.01);
  }
  for (int k = 0; k < 4; ++k) EXPECT_EQ(matched[k], 1) << "side " << k;
}

INSTANTIATE_TEST_SUITE_P(RunLowLevelSerial, RectangleTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "AntiAliased" : "Aliased";
                         });

// Seeded noise of sigma 5 grey levels on grey 128 (well above JPEG and sensor noise).
cv::Mat NoiseImage(uint64_t seed) {
  cv::Mat image = FlatImage(kVga, 128);
  AddGaussianNoise(image, 5.0, seed);
  return image;
}

// Pure noise holds no straight edges: the thresholds must keep its gradient maxima from
// linking into chains that are straight for min_length_px, so at most a handful of lines may
// appear. The bound is kept an order of magnitude below what a textured scene of 60 polygons
// gives (165 and 192 lines for seeds 5 and 6), so "few" is measured against real structure.
constexpr uint32_t kMaxNoiseLines = 10;
constexpr uint32_t kMinTexturedLines = 10 * kMaxNoiseLines;

TEST(RunLowLevelSerial, GaussianNoiseGivesFewLines) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const LowLevelFrame frame = Detect(NoiseImage(seed));
    EXPECT_LE(frame.summary().lines, kMaxNoiseLines) << "seed " << seed;
  }
}

TEST(RunLowLevelSerial, TexturedSceneGivesManyLines) {
  for (uint64_t seed = 5; seed <= 6; ++seed) {
    const LowLevelFrame frame = Detect(RandomPolygonScene(kVga, 60, seed, /*margin=*/0));
    EXPECT_GE(frame.summary().lines, kMinTexturedLines) << "seed " << seed;
  }
}

// Lines are matched between the two runs after shifting by (dx, dy): every line of one has a
// line of the other with both end points within kTranslationTolerancePx (float rounding only).
constexpr double kTranslationTolerancePx = 1e-3;

TEST(RunLowLevelSerial, LinesFollowAnIntegerTranslation) {
  // Both images are crops of one canvas whose content stays kMargin px inside either crop,
  // so image b is image a moved by exactly (dx, dy).
  constexpr int kMargin = 40;
  const cv::Mat canvas = RandomPolygonScene({kVga.width + 2 * kMargin, kVga.height + 2 * kMargin},
                                            30, /*seed=*/17, /*margin=*/2 * kMargin);
  const cv::Mat a = canvas(cv::Rect(kMargin, kMargin, kVga.width, kVga.height)).clone();
  for (const cv::Point d : {cv::Point(7, -3), cv::Point(-13, 21), cv::Point(1, 0)}) {
    SCOPED_TRACE("shift " + ::testing::PrintToString(d));
    const cv::Mat b =
        canvas(cv::Rect(kMargin - d.x, kMargin - d.y, kVga.width, kVga.height)).clone();
    const std::vector<LineRecord> la = RecordsOf(Detect(a).lines());
    const std::vector<LineRecord> lb = RecordsOf(Detect(b).lines());
    ASSERT_GT(la.size(), 50u);
    ASSERT_EQ(la.size(), lb.size());
    std::vector<uint8_t> used(lb.size(), 0);
    for (const LineRecord& l : la) {
      const double dx = d.x, dy = d.y;
      const double x1 = l.x1 + dx, y1 = l.y1 + dy, x2 = l.x2 + dx, y2 = l.y2 + dy;
      std::size_t best = lb.size();
      double best_err = 1e9;
      for (std::size_t j = 0; j < lb.size(); ++j) {
        const double err = std::max({std::abs(lb[j].x1 - x1), std::abs(lb[j].y1 - y1),
                                     std::abs(lb[j].x2 - x2), std::abs(lb[j].y2 - y2)});
        if (!used[j] && err < best_err) {
          best_err = err;
          best = j;
        }
      }
      ASSERT_LT(best, lb.size());
      EXPECT_LE(best_err, kTranslationTolerancePx) << ::testing::PrintToString(l);
      used[best] = 1;
      EXPECT_EQ(lb[best].last_edgel - lb[best].first_edgel, l.last_edgel - l.first_edgel);
    }
  }
}

TEST(RunLowLevelSerial, SummaryMatchesTheStores) {
  const LowLevelFrame frame = Detect(RandomPolygonScene(kVga, 40, /*seed=*/9, 0));
  const LowLevelSummary& s = frame.summary();
  EXPECT_EQ(s.lines, frame.lines().Size());
  EXPECT_EQ(s.segments, frame.segments().Size());
  EXPECT_EQ(s.edgels, frame.segments().EdgelCount());
  EXPECT_GE(s.maxima, s.edgels);
  EXPECT_GT(s.thresholds.high, 0);
  EXPECT_LE(s.thresholds.low, s.thresholds.high);
  EXPECT_DOUBLE_EQ(s.p_e, static_cast<double>(s.edgels) / (kVga.width * kVga.height));
  EXPECT_DOUBLE_EQ(s.p_ee, 1.0 - static_cast<double>(s.segments) / s.edgels);
  EXPECT_THAT(frame.lines().ColumnSizes(), ::testing::Each(frame.lines().Size()));
}

TEST(RunLowLevelSerial, LinesAreInsideTheImageAndLongEnough) {
  const LowLevelOptions options;
  const LowLevelFrame frame = Detect(RandomPolygonScene(kVga, 40, /*seed=*/21, 0), options);
  const LineStore& lines = frame.lines();
  ASSERT_GT(lines.Size(), 0u);
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const LineId id(i);
    for (const float x : {lines.x1(id), lines.x2(id)}) {
      EXPECT_GE(x, -0.5f);
      EXPECT_LE(x, static_cast<float>(kVga.width) - 0.5f);
    }
    for (const float y : {lines.y1(id), lines.y2(id)}) {
      EXPECT_GE(y, -0.5f);
      EXPECT_LE(y, static_cast<float>(kVga.height) - 0.5f);
    }
    EXPECT_GE(lines.length(id), options.lines.min_length_px);
    EXPECT_GE(lines.edgel_count(id), static_cast<uint32_t>(options.lines.min_edgels));
    // Reference 2.3: significance = -N ln(p_ee) for a line of N edgels, positive.
    // (ASSERT: one report, not one per line.)
    const double n = lines.edgel_count(id);
    ASSERT_GT(lines.significance(id), 0.0f) << "line " << i;
    ASSERT_NEAR(lines.significance(id), -n * std::log(frame.summary().p_ee), 1e-5 * n)
        << "line " << i << " of " << n << " edgels";
    // The edgels lie in the line's segment.
    const SegmentId seg = lines.segment(id);
    ASSERT_LT(seg.value, frame.segments().Size());
    EXPECT_GE(lines.first_edgel(id), frame.segments().Begin(seg));
    EXPECT_LT(lines.last_edgel(id), frame.segments().End(seg));
  }
}

TEST(RunLowLevelSerial, ReusedFrameGivesTheSameResultAsAFreshOne) {
  const cv::Mat first = RandomPolygonScene(kVga, 40, /*seed=*/31, 0);
  const cv::Mat second = RandomPolygonScene({320, 200}, 15, /*seed=*/32, 0);
  LowLevelFrame reused;
  RunLowLevelSerial(ViewOfMat(first), {}, reused);
  RunLowLevelSerial(ViewOfMat(second), {}, reused);  // smaller: buffers are reused
  const LowLevelFrame fresh = Detect(second);
  EXPECT_EQ(RecordsOf(reused.lines()), RecordsOf(fresh.lines()));
  EXPECT_EQ(reused.summary().edgels, fresh.summary().edgels);
  EXPECT_EQ(reused.summary().width, 320);
  RunLowLevelSerial(ViewOfMat(first), {}, reused);  // and larger again
  EXPECT_EQ(RecordsOf(reused.lines()), RecordsOf(Detect(first).lines()));
}

TEST(RunLowLevelSerial, StridedViewGivesTheSameLinesAsACopy) {
  const cv::Mat canvas = RandomPolygonScene({700, 500}, 40, /*seed=*/41, 0);
  const cv::Mat roi = canvas(cv::Rect(30, 10, 640, 480));  // stride 700
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_EQ(RecordsOf(Detect(roi).lines()), RecordsOf(Detect(roi.clone()).lines()));
}

}  // namespace
}  // namespace gestalt
