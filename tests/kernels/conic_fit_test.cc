// Tests of the direct least-squares ellipse fit (kernels/conic_fit.h): exact recovery from
// points on ellipses over centres, sizes, axis ratios, orientations and arcs; accuracy under
// Gaussian noise; the failure cases; the fit from conic moments (equal to the direct fit,
// additive over point sets, well-conditioned far from the frame's origin); and the conic to
// ellipse conversion.
#include "kernels/conic_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace gestalt {
namespace {

constexpr double kPi = std::numbers::pi;

// Tolerances of the recovery of exact ellipses (centre and axes: relative or absolute, px;
// angle: rad). The sampled points are rounded to float, which moves them by up to half a float
// step at the largest coordinate (the step is 6e-5 px at 1000 px); the fit is exact up to that
// rounding propagated through the fit, with a gain that grows on short arcs and, for the angle, as
// the ellipse nears a circle (the axis direction of a near-circle is ill-determined).
constexpr double kExactRelTolerance = 1e-6;
constexpr double kExactAbsTolerancePx = 1e-4;
constexpr double kExactAngleTolerance = 1e-6;
// Error allowed per input rounding step (px per px; for the angle, rad times a - b per px).
// Largest seen: 3.4 on full and half arcs, 40 on quarter arcs.
constexpr double kRoundingGain = 8;
constexpr double kQuarterArcRoundingGain = 128;

struct Points {
  std::vector<float> x, y;
};

// `count` points on the ellipse at parameters t from t0 to t0 + span (span < 2 pi includes
// both ends; a full turn excludes the repeated end).
Points Sample(const Ellipse& e, int count, double t0, double span) {
  Points p;
  const bool full = span >= 2 * kPi;
  const double step = span / (full ? count : count - 1);
  const double ca = std::cos(e.angle), sa = std::sin(e.angle);
  for (int i = 0; i < count; ++i) {
    const double t = t0 + step * i;
    const double u = e.a * std::cos(t), v = e.b * std::sin(t);
    p.x.push_back(static_cast<float>(e.cx + ca * u - sa * v));
    p.y.push_back(static_cast<float>(e.cy + sa * u + ca * v));
  }
  return p;
}

// Difference of two axis angles modulo pi, in [0, pi / 2].
double AngleDifference(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

// Spacing of floats at the ellipse's largest coordinate: the rounding step of its points.
double InputStep(const Ellipse& e) {
  const auto m = static_cast<float>(std::max(std::abs(e.cx), std::abs(e.cy)) + e.a);
  return static_cast<double>(std::nextafter(m, 2 * m) - m);
}

// Expects `fit` to recover `truth`, up to the rounding of its points to float; the angle only
// for ellipses that are not circles.
void ExpectRecovered(const Ellipse& truth, const Ellipse& fit, double gain = kRoundingGain) {
  const double step = InputStep(truth);
  const auto near = [&](double expected, double actual, const char* what) {
    const double tolerance =
        std::max({kExactAbsTolerancePx, kExactRelTolerance * std::abs(expected), gain * step});
    EXPECT_LE(std::abs(expected - actual), tolerance)
        << what << ": expected " << expected << ", got " << actual;
  };
  near(truth.cx, fit.cx, "cx");
  near(truth.cy, fit.cy, "cy");
  near(truth.a, fit.a, "a");
  near(truth.b, fit.b, "b");
  EXPECT_GE(fit.a, fit.b);
  EXPECT_GE(fit.angle, 0.0);
  EXPECT_LT(fit.angle, kPi);
  if (truth.a > truth.b) {
    EXPECT_LE(AngleDifference(truth.angle, fit.angle),
              std::max(kExactAngleTolerance, gain * step / (truth.a - truth.b)));
  }
}

TEST(FitEllipseDirect, RecoversExactEllipses) {
  const std::array<std::array<double, 2>, 4> centres = {
      {{0, 0}, {320.5, 240.25}, {-75, 1000}, {1500, 20}}};
  const std::array<double, 4> sizes = {5, 30, 120, 500};  // semi-major axis, px
  const std::array<double, 5> ratios = {1.0, 0.8, 0.5, 0.3, 0.2};
  const std::array<double, 3> arcs = {2 * kPi, kPi, kPi / 2};
  int fits = 0;
  for (const auto& c : centres) {
    for (double a : sizes) {
      for (double ratio : ratios) {
        for (int k = 0; k < 6; ++k) {
          const double angle = k * kPi / 6 + 0.1;
          for (double arc : arcs) {
            const Ellipse truth{c[0], c[1], a, a * ratio, angle};
            const Points p = Sample(truth, 64, 0.3 * k, arc);
            Ellipse fit;
            ASSERT_TRUE(FitEllipseDirect(p.x, p.y, fit));
            SCOPED_TRACE(::testing::Message()
                         << "centre " << c[0] << "," << c[1] << " a " << a << " ratio " << ratio
                         << " angle " << angle << " arc " << arc);
            // A 90 degree arc constrains the ellipse far less: input rounding weighs more.
            ExpectRecovered(truth, fit, arc < kPi ? kQuarterArcRoundingGain : kRoundingGain);
            ++fits;
          }
        }
      }
    }
  }
  EXPECT_EQ(fits, 4 * 4 * 5 * 6 * 3);
}

TEST(FitEllipseDirect, FiveExactPointsDetermineTheEllipse) {
  const Ellipse truth{12, -7, 9, 4, 2.0};
  const Points p = Sample(truth, 5, 0.2, 2 * kPi);
  Ellipse fit;
  ASSERT_TRUE(FitEllipseDirect(p.x, p.y, fit));
  ExpectRecovered(truth, fit);
}

TEST(FitEllipseDirect, FloatExactPointsAreRecoveredToDoublePrecision) {
  // Integer points of x^2 / 100 + y^2 / 25 = 1 (from the 3-4-5 triangle), shifted by an integer
  // centre: exact in float, so only the fit's own double rounding remains.
  constexpr double kDoubleTolerance = 1e-9;
  const std::array<std::array<float, 2>, 12> unit = {{{10, 0},
                                                      {-10, 0},
                                                      {0, 5},
                                                      {0, -5},
                                                      {6, 4},
                                                      {-6, 4},
                                                      {6, -4},
                                                      {-6, -4},
                                                      {8, 3},
                                                      {-8, 3},
                                                      {8, -3},
                                                      {-8, -3}}};
  for (const bool swap : {false, true}) {
    Points p;
    for (const auto& q : unit) {
      p.x.push_back(1234.0f + (swap ? q[1] : q[0]));
      p.y.push_back(567.0f + (swap ? q[0] : q[1]));
    }
    Ellipse fit;
    ASSERT_TRUE(FitEllipseDirect(p.x, p.y, fit));
    EXPECT_NEAR(fit.cx, 1234, kDoubleTolerance);
    EXPECT_NEAR(fit.cy, 567, kDoubleTolerance);
    EXPECT_NEAR(fit.a, 10, kDoubleTolerance);
    EXPECT_NEAR(fit.b, 5, kDoubleTolerance);
    EXPECT_NEAR(fit.angle, swap ? kPi / 2 : 0, kDoubleTolerance);
  }
}

TEST(FitEllipseDirect, CircleHasEqualAxes) {
  const Ellipse truth{64, 48, 25, 25, 0};
  const Points p = Sample(truth, 100, 0, 2 * kPi);
  Ellipse fit;
  ASSERT_TRUE(FitEllipseDirect(p.x, p.y, fit));
  EXPECT_NEAR(fit.a, fit.b, 1e-6);
  EXPECT_NEAR(fit.a, 25, 1e-5);
  EXPECT_NEAR(fit.cx, 64, 1e-5);
  EXPECT_NEAR(fit.cy, 48, 1e-5);
}

TEST(FitEllipseDirect, NoisyPointsGiveACloseEllipse) {
  // Gaussian noise of 0.5 px on a 100 x 40 ellipse, full arc.
  constexpr double kCentreTolerancePx = 0.5;
  constexpr double kAxisTolerancePx = 0.5;
  constexpr double kAngleTolerance = kPi / 180;  // one degree
  const Ellipse truth{250, 180, 100, 40, 0.6};
  Points p = Sample(truth, 400, 0, 2 * kPi);
  std::mt19937_64 rng(20261213);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    p.x[i] += static_cast<float>(noise(rng));
    p.y[i] += static_cast<float>(noise(rng));
  }
  Ellipse fit;
  ASSERT_TRUE(FitEllipseDirect(p.x, p.y, fit));
  EXPECT_NEAR(fit.cx, truth.cx, kCentreTolerancePx);
  EXPECT_NEAR(fit.cy, truth.cy, kCentreTolerancePx);
  EXPECT_NEAR(fit.a, truth.a, kAxisTolerancePx);
  EXPECT_NEAR(fit.b, truth.b, kAxisTolerancePx);
  EXPECT_LE(AngleDifference(truth.angle, fit.angle), kAngleTolerance);
}

TEST(FitEllipseDirect, FewerThanFivePointsFail) {
  const Points p = Sample({10, 10, 5, 3, 0.4}, 4, 0, 2 * kPi);
  Ellipse fit{1, 2, 3, 4, 0.5};
  EXPECT_FALSE(FitEllipseDirect(p.x, p.y, fit));
  EXPECT_FALSE(FitEllipseDirect({}, {}, fit));
  EXPECT_EQ(fit.cx, 1);  // untouched on failure
  EXPECT_EQ(fit.a, 3);
}

TEST(FitEllipseDirect, DegeneratePointSetsFail) {
  Ellipse fit;
  Points line;
  for (int i = 0; i < 20; ++i) {
    line.x.push_back(3.0f + 1.5f * static_cast<float>(i));
    line.y.push_back(7.0f - 0.75f * static_cast<float>(i));
  }
  EXPECT_FALSE(FitEllipseDirect(line.x, line.y, fit));
  const std::vector<float> same(10, 42.0f);
  EXPECT_FALSE(FitEllipseDirect(same, same, fit));
  const std::vector<float> vertical_x(10, 5.0f);
  const std::vector<float> ramp = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  EXPECT_FALSE(FitEllipseDirect(vertical_x, ramp, fit));
}

TEST(FitEllipseDirect, HyperbolaBranchGivesAnEllipse) {
  // The fit is ellipse-specific: exactly one eigenvector meets 4ac - b^2 > 0 for any
  // non-degenerate point set, so points of the hyperbola x^2/9 - y^2/4 = 1 (right branch) give
  // the nearest ellipse in the algebraic sense, never the hyperbola. Callers that need to reject
  // such fits check the residuals themselves.
  Points p;
  for (int i = -10; i <= 10; ++i) {
    const double t = 0.15 * i;
    p.x.push_back(static_cast<float>(100 + 3 * std::cosh(t)));
    p.y.push_back(static_cast<float>(50 + 2 * std::sinh(t)));
  }
  Ellipse fit;
  ASSERT_TRUE(FitEllipseDirect(p.x, p.y, fit));
  EXPECT_TRUE(std::isfinite(fit.cx) && std::isfinite(fit.cy));
  EXPECT_TRUE(std::isfinite(fit.a) && std::isfinite(fit.angle));
  EXPECT_GE(fit.a, fit.b);
  EXPECT_GT(fit.b, 0);
  EXPECT_GT(fit.cx, 103);  // inside the branch, whose vertex is at x = 103
}

// --- FitEllipseMoments ---

// The frame the engine uses for a VGA image (engine/ellipses.cc): the image centre and half
// its larger side, so that pixel coordinates map to about [-1, 1].
constexpr MomentFrame kVgaFrame{320.0, 240.0, 1.0 / 320.0};

ConicMoments MomentsOf(const Points& p, const MomentFrame& frame, std::size_t begin = 0,
                       std::size_t end = SIZE_MAX) {
  ConicMoments m;
  for (std::size_t i = begin; i < std::min(end, p.x.size()); ++i) m.Add(frame, p.x[i], p.y[i]);
  return m;
}

// Relative agreement of two fits of the same points, measured against the ellipse's size
// (the centre's coordinates have no scale of their own). Both solve the same 3x3 problem, but
// the moments are summed in the frame and re-centred afterwards, which cancels digits when the
// ellipse is small and far from the frame's origin: below 1e-13 for the ellipses around the
// image centre, up to 2e-7 seen for half of a 10 x 4 ellipse at (600, 450) and 1.5e-7 for half
// of 12 x 5 at (40, 40).
constexpr double kSameFitRelTolerance = 1e-6;

void ExpectSameFit(const Ellipse& want, const Ellipse& got, double rel = kSameFitRelTolerance) {
  const double scale = want.a;
  EXPECT_NEAR(got.cx, want.cx, rel * scale);
  EXPECT_NEAR(got.cy, want.cy, rel * scale);
  EXPECT_NEAR(got.a, want.a, rel * scale);
  EXPECT_NEAR(got.b, want.b, rel * scale);
  if (want.a - want.b > 1e-3 * want.a) {
    EXPECT_LE(AngleDifference(got.angle, want.angle), rel * scale / (want.a - want.b));
  }
}

TEST(FitEllipseMoments, RecoversExactEllipsesAndEqualsTheDirectFit) {
  const std::array<Ellipse, 6> ellipses = {{{320, 240, 80, 48, 0.3},
                                            {100.5, 380.25, 120, 24, 2.0},
                                            {500, 90, 60, 60, 0},
                                            {320, 240, 300, 200, 1.2},
                                            {40, 40, 12, 5, 0.8},
                                            {610, 20, 30, 6, 2.9}}};
  for (const Ellipse& truth : ellipses) {
    for (const double arc : {2 * kPi, kPi}) {
      SCOPED_TRACE(::testing::Message()
                   << "ellipse " << truth.cx << "," << truth.cy << " " << truth.a << "x" << truth.b
                   << " angle " << truth.angle << " arc " << arc);
      const Points p = Sample(truth, 200, 0.7, arc);
      Ellipse moments_fit, direct_fit;
      ASSERT_TRUE(FitEllipseMoments(MomentsOf(p, kVgaFrame), kVgaFrame, moments_fit));
      ASSERT_TRUE(FitEllipseDirect(p.x, p.y, direct_fit));
      ExpectRecovered(truth, moments_fit);
      ExpectSameFit(direct_fit, moments_fit);
    }
  }
}

TEST(FitEllipseMoments, MomentsOfTwoHalvesAddUpToTheWhole) {
  const Ellipse truth{250, 200, 90, 40, 0.9};
  const Points p = Sample(truth, 240, 0.1, 2 * kPi);
  const std::size_t half = p.x.size() / 2;
  ConicMoments sum = MomentsOf(p, kVgaFrame, 0, half);
  sum.Add(MomentsOf(p, kVgaFrame, half));
  const ConicMoments whole = MomentsOf(p, kVgaFrame);
  EXPECT_EQ(sum.count(), whole.count());
  // The sums are the same up to the order of the additions.
  for (std::size_t i = 0; i < whole.m.size(); ++i) {
    EXPECT_NEAR(sum.m[i], whole.m[i], 1e-12 * std::max(1.0, std::abs(whole.m[i]))) << "m" << i;
  }
  Ellipse from_sum, from_whole;
  ASSERT_TRUE(FitEllipseMoments(sum, kVgaFrame, from_sum));
  ASSERT_TRUE(FitEllipseMoments(whole, kVgaFrame, from_whole));
  ExpectSameFit(from_whole, from_sum);
  ExpectRecovered(truth, from_sum);
}

TEST(FitEllipseMoments, HalvesOfDyadicPointsGiveTheIdenticalFit) {
  // Points rounded to 1/4 px in a frame scaled by a power of two: every power x^p y^q and every
  // sum of them is exact in double, so the order of the additions cannot matter and the fit
  // from two halves is bit for bit the fit from the whole.
  const MomentFrame frame{0.0, 0.0, 1.0 / 512.0};
  const Points exact = Sample({300, 220, 100, 55, 0.4}, 160, 0.0, 2 * kPi);
  Points p;
  for (std::size_t i = 0; i < exact.x.size(); ++i) {
    p.x.push_back(std::round(exact.x[i] * 4.0f) / 4.0f);
    p.y.push_back(std::round(exact.y[i] * 4.0f) / 4.0f);
  }
  const ConicMoments whole = MomentsOf(p, frame);
  for (const std::size_t split : {std::size_t{1}, std::size_t{37}, p.x.size() / 2}) {
    ConicMoments sum = MomentsOf(p, frame, split);
    sum.Add(MomentsOf(p, frame, 0, split));  // the second half first, too
    EXPECT_EQ(sum.m, whole.m) << "split " << split;
    Ellipse from_sum, from_whole;
    ASSERT_TRUE(FitEllipseMoments(sum, frame, from_sum));
    ASSERT_TRUE(FitEllipseMoments(whole, frame, from_whole));
    EXPECT_EQ(from_sum.cx, from_whole.cx);
    EXPECT_EQ(from_sum.cy, from_whole.cy);
    EXPECT_EQ(from_sum.a, from_whole.a);
    EXPECT_EQ(from_sum.b, from_whole.b);
    EXPECT_EQ(from_sum.angle, from_whole.angle);
  }
}

TEST(FitEllipseMoments, SmallEllipseFarFromTheFrameOrigin) {
  // a = 10, b = 4 at (600, 450) in the VGA frame: the ellipse spans 0.06 frame units at 0.9
  // from the origin, so the raw fourth-order moments are 10^5 times its centred ones and the
  // re-centring cancels about five digits. The fit must still match the direct one.
  const Ellipse truth{600, 450, 10, 4, 0.6};
  for (const double arc : {2 * kPi, kPi}) {
    SCOPED_TRACE(::testing::Message() << "arc " << arc);
    const Points p = Sample(truth, 60, 0.2, arc);
    Ellipse moments_fit, direct_fit;
    ASSERT_TRUE(FitEllipseMoments(MomentsOf(p, kVgaFrame), kVgaFrame, moments_fit));
    ASSERT_TRUE(FitEllipseDirect(p.x, p.y, direct_fit));
    ExpectRecovered(truth, moments_fit);
    ExpectSameFit(direct_fit, moments_fit);
  }
}

TEST(FitEllipseMoments, FailsOnTooFewOrCollinearPointsAndABadFrame) {
  Ellipse fit{1, 2, 3, 2, 0.5};
  const Points four = Sample({100, 100, 20, 10, 0.3}, 4, 0, 2 * kPi);
  EXPECT_FALSE(FitEllipseMoments(MomentsOf(four, kVgaFrame), kVgaFrame, fit));
  EXPECT_FALSE(FitEllipseMoments(ConicMoments{}, kVgaFrame, fit));
  Points line;
  for (int i = 0; i < 20; ++i) {
    line.x.push_back(3.0f + 1.5f * static_cast<float>(i));
    line.y.push_back(7.0f - 0.75f * static_cast<float>(i));
  }
  EXPECT_FALSE(FitEllipseMoments(MomentsOf(line, kVgaFrame), kVgaFrame, fit));
  const Points good = Sample({100, 100, 20, 10, 0.3}, 50, 0, 2 * kPi);
  EXPECT_FALSE(FitEllipseMoments(MomentsOf(good, kVgaFrame), MomentFrame{320, 240, 0}, fit));
  EXPECT_EQ(fit.cx, 1);  // untouched on failure
  EXPECT_EQ(fit.a, 3);
}

TEST(ConicToEllipse, ConvertsAnAxisAlignedEllipse) {
  // (x - 3)^2 / 16 + (y + 2)^2 / 4 = 1, times -16: any scale and sign.
  // x^2 + 4 y^2 - 6x + 16y + 9 + 16 - 16 = 0.
  const std::array<double, 6> conic = {-1, 0, -4, 6, -16, -9};
  Ellipse e;
  ASSERT_TRUE(ConicToEllipse(conic, e));
  EXPECT_NEAR(e.cx, 3, 1e-12);
  EXPECT_NEAR(e.cy, -2, 1e-12);
  EXPECT_NEAR(e.a, 4, 1e-12);
  EXPECT_NEAR(e.b, 2, 1e-12);
  EXPECT_NEAR(e.angle, 0, 1e-12);
}

TEST(ConicToEllipse, MajorAxisAlongYIsAtHalfPi) {
  const std::array<double, 6> conic = {4, 0, 1, 0, 0, -16};  // a = 4 along y, b = 2 along x
  Ellipse e;
  ASSERT_TRUE(ConicToEllipse(conic, e));
  EXPECT_NEAR(e.a, 4, 1e-12);
  EXPECT_NEAR(e.b, 2, 1e-12);
  EXPECT_NEAR(e.angle, kPi / 2, 1e-12);
}

TEST(ConicToEllipse, RejectsNonEllipses) {
  Ellipse e;
  EXPECT_FALSE(ConicToEllipse({1, 0, -1, 0, 0, -1}, e));  // hyperbola
  EXPECT_FALSE(ConicToEllipse({1, 0, 0, 0, -1, 0}, e));   // parabola
  EXPECT_FALSE(ConicToEllipse({1, 0, 1, 0, 0, 1}, e));    // imaginary ellipse
  EXPECT_FALSE(ConicToEllipse({1, 0, 1, 0, 0, 0}, e));    // a single point
}

}  // namespace
}  // namespace gestalt
