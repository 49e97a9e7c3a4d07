// Checks EDCircles' output convention as bench/tools/edcircles_convert.h reads it: ellipses of
// known centre, semi-axes and angle are drawn with cv::ellipse (anti-aliased, 640 x 480; filled
// discs and 2 px outlines), EdgeDrawing detectEdges + detectEllipses runs with its default
// parameters, and FromEdCircles() of the detection closest to the drawn ellipse must give the
// centre within 1.5 px, both semi-axes within 2 px (of the outline's band, from its inner to its
// outer edge: EDCircles may lock onto either edge of a 2 px line) and, unless the ellipse is
// nearly a circle (b / a >= 0.9, where the axis direction is ill-defined), the angle within 3
// degrees.
// cv::ellipse takes semi-axes (axes.width along `angle`) and the angle in degrees from +x
// toward +y, the convention PeerEllipse uses. A wrong reading of the Vec6d (axes as r + a and
// r + b, a along theta) or of the angle (its [-45, 45] range) fails these checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_drawing.hpp>
#include <string>
#include <vector>

#include "bench/tools/edcircles_convert.h"

namespace gestalt {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kCentreTolerancePx = 1.5;
constexpr double kAxisTolerancePx = 2;
constexpr double kAngleToleranceDeg = 3;
constexpr double kRoundRatio = 0.9;   // b / a at and above which the angle is not checked
constexpr int kOutlineThickness = 2;  // px, centred on the drawn ellipse

// Fractional bits of the drawn centre and axes: cv::ellipse draws at sub-pixel positions.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

// Difference of two axis directions, degrees in [0, 90].
double AngleDiffDeg(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180 - d);
}

// Distance of a detected semi-axis from the drawn one's band [drawn - half, drawn + half].
double AxisError(double detected, double drawn, double half_band) {
  return std::max(0.0, std::abs(detected - drawn) - half_band);
}

// The image of one drawn ellipse: a bright filled ellipse on grey, or a dark 2 px outline.
cv::Mat Draw(const PeerEllipse& e, bool filled) {
  cv::Mat image(kHeight, kWidth, CV_8UC1, cv::Scalar(filled ? 60 : 200));
  const cv::Point centre(static_cast<int>(std::lround(e.cx * kScale)),
                         static_cast<int>(std::lround(e.cy * kScale)));
  const cv::Size axes(static_cast<int>(std::lround(e.a * kScale)),
                      static_cast<int>(std::lround(e.b * kScale)));
  cv::ellipse(image, centre, axes, e.angle_deg, 0, 360, cv::Scalar(filled ? 200 : 40),
              filled ? cv::FILLED : kOutlineThickness, cv::LINE_AA, kShift);
  return image;
}

std::vector<cv::Vec6d> DetectEdCircles(const cv::Mat& gray) {
  cv::Ptr<cv::ximgproc::EdgeDrawing> ed = cv::ximgproc::createEdgeDrawing();
  ed->detectEdges(gray);
  std::vector<cv::Vec6d> raw;
  ed->detectEllipses(raw);
  return raw;
}

// Centre distance plus axis differences: the detection that matches the drawn ellipse best.
double Mismatch(const PeerEllipse& d, const PeerEllipse& truth) {
  return std::hypot(d.cx - truth.cx, d.cy - truth.cy) + std::abs(d.a - truth.a) +
         std::abs(d.b - truth.b);
}

struct Case {
  double ratio;      // b / a of the drawn ellipse
  double angle_deg;  // its angle
  bool filled;
};

std::string Name(const testing::TestParamInfo<Case>& info) {
  const Case& c = info.param;
  return std::string(c.filled ? "Filled" : "Outline") + "Ratio" +
         std::to_string(static_cast<int>(std::lround(c.ratio * 10))) + "Angle" +
         std::to_string(static_cast<int>(c.angle_deg));
}

class EdCirclesConventionTest : public testing::TestWithParam<Case> {};

TEST_P(EdCirclesConventionTest, ConvertedDetectionMatchesTheDrawnEllipse) {
  const Case& c = GetParam();
  // A centre off the pixel grid and off the image centre, so that a half-pixel or a
  // transposed-coordinate error shows.
  const PeerEllipse truth{301.25, 228.75, 150, 150 * c.ratio, c.angle_deg};
  const std::vector<cv::Vec6d> raw = DetectEdCircles(Draw(truth, c.filled));
  ASSERT_FALSE(raw.empty()) << "EDCircles found nothing";

  const cv::Vec6d* best = nullptr;
  double best_mismatch = std::numeric_limits<double>::infinity();
  for (const cv::Vec6d& v : raw) {
    const double m = Mismatch(FromEdCircles(v), truth);
    if (m < best_mismatch) {
      best_mismatch = m;
      best = &v;
    }
  }
  ASSERT_NE(best, nullptr);
  const PeerEllipse e = FromEdCircles(*best);
  const cv::Vec6d& v = *best;
  // The raw tuple and the conversion, for the record (the evidence of the convention).
  std::printf(
      "  drawn (%.2f, %.2f, %.1f, %.1f, %5.1f) raw (%.2f, %.2f, %.2f, %.2f, %.2f, %6.2f)"
      " -> (%.2f, %.2f, %.2f, %.2f, %6.2f) of %zu\n",
      truth.cx, truth.cy, truth.a, truth.b, truth.angle_deg, v[0], v[1], v[2], v[3], v[4], v[5],
      e.cx, e.cy, e.a, e.b, e.angle_deg, raw.size());

  EXPECT_TRUE(IsValid(e));
  EXPECT_NEAR(e.cx, truth.cx, kCentreTolerancePx);
  EXPECT_NEAR(e.cy, truth.cy, kCentreTolerancePx);
  const double half_band = c.filled ? 0 : 0.5 * kOutlineThickness;
  EXPECT_LE(AxisError(e.a, truth.a, half_band), kAxisTolerancePx) << "a = " << e.a;
  EXPECT_LE(AxisError(e.b, truth.b, half_band), kAxisTolerancePx) << "b = " << e.b;
  EXPECT_GE(e.angle_deg, 0);
  EXPECT_LT(e.angle_deg, 180);
  if (c.ratio < kRoundRatio) {
    EXPECT_LE(AngleDiffDeg(e.angle_deg, truth.angle_deg), kAngleToleranceDeg)
        << "converted angle " << e.angle_deg << ", drawn " << truth.angle_deg;
  }
}

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (const bool filled : {true, false}) {
    for (const double ratio : {1.0, 0.6, 0.3}) {
      for (const double angle : {0.0, 30.0, 100.0}) cases.push_back({ratio, angle, filled});
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Drawn, EdCirclesConventionTest, testing::ValuesIn(Cases()), Name);

// The conversion on hand-made tuples: circles, the swap past 45 degrees, angle wrapping.
TEST(FromEdCirclesTest, CircleHasEqualAxes) {
  const PeerEllipse e = FromEdCircles(cv::Vec6d(10, 20, 7, 0, 0, 0));
  EXPECT_DOUBLE_EQ(e.cx, 10);
  EXPECT_DOUBLE_EQ(e.cy, 20);
  EXPECT_DOUBLE_EQ(e.a, 7);
  EXPECT_DOUBLE_EQ(e.b, 7);
  EXPECT_DOUBLE_EQ(e.angle_deg, 0);
  EXPECT_TRUE(IsValid(e));
}

TEST(FromEdCirclesTest, LongerAxisAlongThetaKeepsTheta) {
  const PeerEllipse e = FromEdCircles(cv::Vec6d(1, 2, 0, 50, 30, 20));
  EXPECT_DOUBLE_EQ(e.a, 50);
  EXPECT_DOUBLE_EQ(e.b, 30);
  EXPECT_DOUBLE_EQ(e.angle_deg, 20);
}

TEST(FromEdCirclesTest, ShorterAxisAlongThetaSwapsAndTurns) {
  const PeerEllipse e = FromEdCircles(cv::Vec6d(1, 2, 0, 30, 50, 20));
  EXPECT_DOUBLE_EQ(e.a, 50);
  EXPECT_DOUBLE_EQ(e.b, 30);
  EXPECT_DOUBLE_EQ(e.angle_deg, 110);
}

TEST(FromEdCirclesTest, NegativeThetaWrapsIntoHalfTurn) {
  EXPECT_DOUBLE_EQ(FromEdCircles(cv::Vec6d(0, 0, 0, 50, 30, -30)).angle_deg, 150);
  EXPECT_DOUBLE_EQ(FromEdCircles(cv::Vec6d(0, 0, 0, 30, 50, -30)).angle_deg, 60);
  EXPECT_DOUBLE_EQ(FromEdCircles(cv::Vec6d(0, 0, 0, 30, 50, 90)).angle_deg, 0);
}

TEST(FromEdCirclesTest, DegenerateFitIsInvalid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(IsValid(FromEdCircles(cv::Vec6d(0, 0, 0, nan, 30, 10))));
  EXPECT_FALSE(IsValid(FromEdCircles(cv::Vec6d(0, 0, 0, 0, 0, 0))));
}

}  // namespace
}  // namespace gestalt
