// Tests of the arc kernels (kernels/arcs.h): the circle through three points, the Kasa circle
// fit, the sagitta of an arc, and the RANSAC cutting of edgel chains into arcs -- one arc on a
// circular arc, none on straight lines, the end of an arc at its junction with a line, and the
// same marks for the same seed.
#include "kernels/arcs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

namespace gestalt {
namespace {

constexpr double kPi = std::numbers::pi;

struct Chain {
  std::vector<float> x, y;
  void Add(double px, double py) {
    x.push_back(static_cast<float>(px));
    y.push_back(static_cast<float>(py));
  }
  std::size_t size() const { return x.size(); }
};

// `count` points of the circle at angles t0 .. t0 + span (both ends included).
Chain CirclePoints(const Circle& c, int count, double t0, double span) {
  Chain p;
  for (int i = 0; i < count; ++i) {
    const double t = t0 + span * i / (count - 1);
    p.Add(c.cx + c.r * std::cos(t), c.cy + c.r * std::sin(t));
  }
  return p;
}

// Points of the circle about `spacing` px apart along it: the density of an edgel chain.
Chain CircleArc(const Circle& c, double t0, double span, double spacing = 1.0) {
  const int count = static_cast<int>(std::ceil(c.r * span / spacing)) + 1;
  return CirclePoints(c, count, t0, span);
}

// The marks CutArcs() leaves, as [first, last] ranges in chain order.
struct ArcRange {
  uint32_t first, last;
};
std::vector<ArcRange> Ranges(const std::vector<uint8_t>& marks) {
  std::vector<ArcRange> out;
  uint32_t first = 0;
  bool open = false;
  for (uint32_t i = 0; i < marks.size(); ++i) {
    if (marks[i] & kArcFirst) {
      EXPECT_FALSE(open) << "arc starting at " << i << " inside another";
      first = i;
      open = true;
    }
    if (marks[i] & kArcLast) {
      EXPECT_TRUE(open) << "arc ending at " << i << " without a start";
      out.push_back({first, i});
      open = false;
    }
  }
  EXPECT_FALSE(open) << "unterminated arc";
  return out;
}

std::vector<uint8_t> Cut(const Chain& chain, uint64_t seed, const ArcFitOptions& options = {},
                         int* count = nullptr) {
  std::vector<uint8_t> marks(chain.size(), 0);
  const int n = CutArcs(chain.x, chain.y, options, seed, marks);
  if (count != nullptr) *count = n;
  EXPECT_EQ(static_cast<std::size_t>(n), Ranges(marks).size());
  return marks;
}

// --- CircleThrough ---

TEST(CircleThrough, ExactOnThreePointsOfACircle) {
  constexpr double kTolerance = 1e-9;
  for (const Circle truth : {Circle{12.5, -3.25, 7}, Circle{320.5, 240.25, 150}, Circle{0, 0, 2}}) {
    for (const auto& t : {std::array<double, 3>{0.3, 1.7, 4.0}, std::array<double, 3>{0, 0.1, 0.2},
                          std::array<double, 3>{5.0, 1.0, 3.0}}) {
      Circle c;
      ASSERT_TRUE(CircleThrough(
          truth.cx + truth.r * std::cos(t[0]), truth.cy + truth.r * std::sin(t[0]),
          truth.cx + truth.r * std::cos(t[1]), truth.cy + truth.r * std::sin(t[1]),
          truth.cx + truth.r * std::cos(t[2]), truth.cy + truth.r * std::sin(t[2]), c));
      EXPECT_NEAR(c.cx, truth.cx, kTolerance * truth.r);
      EXPECT_NEAR(c.cy, truth.cy, kTolerance * truth.r);
      EXPECT_NEAR(c.r, truth.r, kTolerance * truth.r);
    }
  }
}

TEST(CircleThrough, FalseForCollinearAndCoincidentPoints) {
  Circle c{1, 2, 3};
  EXPECT_FALSE(CircleThrough(0, 0, 1, 1, 2, 2, c));
  EXPECT_FALSE(CircleThrough(10, 5, 30, 5, 20, 5, c));   // middle point not in the middle
  EXPECT_FALSE(CircleThrough(7, -1, 7, 40, 7, 300, c));  // vertical
  EXPECT_FALSE(CircleThrough(3, 4, 3, 4, 3, 4, c));      // one point thrice
  EXPECT_FALSE(CircleThrough(3, 4, 3, 4, 9, 1, c));      // two coincide: no unique circle
  EXPECT_EQ(c.cx, 1);                                    // untouched on failure
  EXPECT_EQ(c.r, 3);
}

// --- FitCircleKasa ---

// The points are rounded to float (a step of 3e-5 px at 400 px); Kasa's fit is exact on exact
// circle points, so only that rounding remains, amplified on short arcs (largest seen: 1.3e-6
// px on the full circles, 5e-5 px on the 60 degree arcs).
constexpr double kKasaFullTolerancePx = 1e-5;
constexpr double kKasaArcTolerancePx = 5e-4;

TEST(FitCircleKasa, ExactOnAFullCircle) {
  for (const Circle truth : {Circle{320.5, 240.25, 50}, Circle{-20, 13, 3}, Circle{100, 60, 400}}) {
    const Chain p = CirclePoints(truth, 100, 0.2, 2 * kPi * 99 / 100);
    Circle c;
    ASSERT_TRUE(FitCircleKasa(p.x, p.y, c));
    EXPECT_NEAR(c.cx, truth.cx, kKasaFullTolerancePx);
    EXPECT_NEAR(c.cy, truth.cy, kKasaFullTolerancePx);
    EXPECT_NEAR(c.r, truth.r, kKasaFullTolerancePx);
  }
}

TEST(FitCircleKasa, ExactOnASixtyDegreeArc) {
  for (const double t0 : {0.0, 1.0, 2.5, 4.0}) {
    const Circle truth{320.5, 240.25, 80};
    const Chain p = CirclePoints(truth, 40, t0, kPi / 3);
    Circle c;
    ASSERT_TRUE(FitCircleKasa(p.x, p.y, c));
    EXPECT_NEAR(c.cx, truth.cx, kKasaArcTolerancePx) << "t0 " << t0;
    EXPECT_NEAR(c.cy, truth.cy, kKasaArcTolerancePx) << "t0 " << t0;
    EXPECT_NEAR(c.r, truth.r, kKasaArcTolerancePx) << "t0 " << t0;
  }
}

TEST(FitCircleKasa, ThreePointsGiveTheirCircle) {
  const Chain p = CirclePoints({5, 6, 4}, 3, 0.5, 2.0);
  Circle c;
  ASSERT_TRUE(FitCircleKasa(p.x, p.y, c));
  EXPECT_NEAR(c.cx, 5, 1e-5);
  EXPECT_NEAR(c.cy, 6, 1e-5);
  EXPECT_NEAR(c.r, 4, 1e-5);
}

TEST(FitCircleKasa, FailsOnTooFewOrCollinearPoints) {
  Circle c{1, 2, 3};
  const std::vector<float> two = {0, 1};
  EXPECT_FALSE(FitCircleKasa(two, two, c));
  EXPECT_FALSE(FitCircleKasa({}, {}, c));
  std::vector<float> lx, ly;
  for (int i = 0; i < 30; ++i) {
    lx.push_back(2.0f + 1.5f * static_cast<float>(i));
    ly.push_back(7.0f - 0.75f * static_cast<float>(i));
  }
  EXPECT_FALSE(FitCircleKasa(lx, ly, c));
  const std::vector<float> same(10, 4.0f);
  EXPECT_FALSE(FitCircleKasa(same, same, c));
  EXPECT_EQ(c.r, 3);  // untouched on failure
}

// --- ArcSagitta ---

TEST(ArcSagitta, HalfCircleIsTheRadius) {
  const Circle c{10, 20, 7};
  // From (17, 20) to (3, 20) through (10, 27) (below, y down) or through (10, 13) (above).
  EXPECT_NEAR(ArcSagitta(c, 17, 20, 3, 20, 10, 27), 7, 1e-12);
  EXPECT_NEAR(ArcSagitta(c, 17, 20, 3, 20, 10, 13), 7, 1e-12);
}

TEST(ArcSagitta, MinorAndMajorArcs) {
  const Circle c{0, 0, 10};
  const double h = 10 * std::cos(kPi / 4);  // chord of a quarter circle at distance h from c
  // The quarter from angle -45 to 45 degrees through angle 0: sagitta r - h.
  EXPECT_NEAR(ArcSagitta(c, h, -h, h, h, 10, 0), 10 - h, 1e-12);
  // The other three quarters, through angle 180 degrees: r + h.
  EXPECT_NEAR(ArcSagitta(c, h, -h, h, h, -10, 0), 10 + h, 1e-12);
  // A closed arc (equal end points) is the whole circle: its diameter.
  EXPECT_NEAR(ArcSagitta(c, 10, 0, 10, 0, -10, 0), 20, 1e-12);
}

// --- CutArcs ---

constexpr uint64_t kSeed = 2407771;

TEST(CutArcs, ACircularArcIsOneArcCoveringIt) {
  for (const Circle c : {Circle{200, 150, 40}, Circle{50.5, 60.25, 12}, Circle{300, 300, 250}}) {
    for (const double span : {kPi / 3, kPi, 1.8 * kPi}) {
      const Chain chain = CircleArc(c, 0.4, span);
      SCOPED_TRACE(::testing::Message()
                   << "r " << c.r << " span " << span << ", " << chain.size() << " edgels");
      int count = -1;
      const std::vector<uint8_t> marks = Cut(chain, kSeed, {}, &count);
      EXPECT_EQ(count, 1);
      const std::vector<ArcRange> arcs = Ranges(marks);
      ASSERT_EQ(arcs.size(), 1u);
      EXPECT_EQ(arcs[0].first, 0u);
      EXPECT_EQ(arcs[0].last, chain.size() - 1);
    }
  }
}

TEST(CutArcs, AClosedCircleIsOneArc) {
  // A whole turn less one edgel spacing: the middle edgel is half a turn from both ends.
  for (const Circle c : {Circle{200, 150, 60}, Circle{50.5, 60.25, 12}}) {
    const int count = static_cast<int>(std::round(2 * kPi * c.r));
    const Chain chain = CirclePoints(c, count, 0.3, 2 * kPi * (count - 1) / count);
    int arcs = -1;
    const std::vector<uint8_t> marks = Cut(chain, kSeed, {}, &arcs);
    EXPECT_EQ(arcs, 1) << "r " << c.r;
  }
}

TEST(CutArcs, TooShortAChainHasNoArc) {
  const ArcFitOptions options;
  const Chain chain = CirclePoints({20, 20, 10}, options.min_edgels - 1, 0, 1.0);
  int count = -1;
  const std::vector<uint8_t> marks = Cut(chain, kSeed, options, &count);
  EXPECT_EQ(count, 0);
  EXPECT_TRUE(std::all_of(marks.begin(), marks.end(), [](uint8_t m) { return m == 0; }));
}

TEST(CutArcs, AStraightLineHasNoArc) {
  // A straight chain fits circles of any large radius within the tolerance: the sagitta test
  // must reject them. Exact lines (up to float rounding), and lines with a deterministic
  // sub-pixel wiggle (edgels are never exactly collinear), in several directions. Every chain
  // stays within 0.3 px of its line, well inside the line splitter's tolerance.
  for (const double wiggle : {0.0, 0.05, 0.3}) {
    for (const double angle : {0.0, 0.37, kPi / 4, kPi / 2, 2.5}) {
      Chain chain;
      const double ux = std::cos(angle), uy = std::sin(angle);
      for (int i = 0; i < 150; ++i) {
        const double w = wiggle * std::sin(1.3 * i);
        chain.Add(300 + ux * i - uy * w, 200 + uy * i + ux * w);
      }
      for (const uint64_t seed : {kSeed, uint64_t{1}, uint64_t{99}}) {
        int count = -1;
        Cut(chain, seed, {}, &count);
        EXPECT_EQ(count, 0) << "angle " << angle << " wiggle " << wiggle << " seed " << seed;
      }
    }
  }
}

// A quarter circle (radius r, 1 px spacing) that runs on into a straight segment of `line`
// edgels. tangent: the segment continues along the arc's end tangent (a rounded corner);
// otherwise it turns away by a 60 degree corner. Returns the index of the junction edgel (the
// last edgel of the quarter circle).
uint32_t QuarterThenLine(double r, int line, bool tangent, Chain& chain) {
  const Circle c{200, 200, r};
  chain = CircleArc(c, 0, kPi / 2);
  const uint32_t junction = static_cast<uint32_t>(chain.size() - 1);
  // The arc runs counterclockwise in angle (increasing t), ending at (cx, cy + r) with tangent
  // (-1, 0).
  const double turn = tangent ? 0.0 : kPi / 3;
  const double dx = -std::cos(turn), dy = -std::sin(turn);
  for (int i = 1; i <= line; ++i) chain.Add(c.cx + dx * i, c.cy + r + dy * i);
  return junction;
}

TEST(CutArcs, QuarterCircleThenLineAtACornerGivesOneArcEndingAtTheJunction) {
  // Past a 60 degree corner the line leaves the circle at once: the arc ends within the
  // tolerance of the junction, and the straight part holds no arc.
  constexpr uint32_t kOverrun = 2;
  for (const double r : {30.0, 50.0, 80.0}) {
    Chain chain;
    const uint32_t junction = QuarterThenLine(r, 60, /*tangent=*/false, chain);
    for (const uint64_t seed : {kSeed, uint64_t{7}, uint64_t{12345}}) {
      SCOPED_TRACE(::testing::Message()
                   << "r " << r << " seed " << seed << ", junction " << junction);
      int count = -1;
      const std::vector<ArcRange> arcs = Ranges(Cut(chain, seed, {}, &count));
      EXPECT_EQ(count, 1);
      if (arcs.empty()) continue;
      EXPECT_EQ(arcs[0].first, 0u);
      EXPECT_GE(arcs[0].last + kOverrun, junction);
      EXPECT_LE(arcs[0].last, junction + kOverrun);
      for (std::size_t k = 1; k < arcs.size(); ++k) {
        ADD_FAILURE() << "arc [" << arcs[k].first << ", " << arcs[k].last
                      << "] on the straight part";
      }
    }
  }
}

TEST(CutArcs, QuarterCircleThenTangentLineGivesAnArcEndingNearTheJunction) {
  // Past a tangent junction the line leaves the circle slowly: s px from the junction, the
  // quarter's edgels are s^2 / (2 r) off the line's extension. A flat circle within the
  // tolerance of the line is a valid arc too (its sagitta can reach min_sagitta_px), and near
  // its end it may lean up to twice the tolerance off the line, so it takes the quarter's
  // edgels up to s^2 / (2 r) <= 3 tolerance before the junction; the quarter's own arc may run
  // as far past it. So the first arc ends within sqrt(6 r tolerance) of the junction (and a
  // second, flat arc may follow).
  const ArcFitOptions options;
  for (const double r : {30.0, 50.0, 80.0}) {
    Chain chain;
    const uint32_t junction = QuarterThenLine(r, 60, /*tangent=*/true, chain);
    const double ambiguous = std::sqrt(6 * r * options.tolerance_px) + 2;
    for (const uint64_t seed : {kSeed, uint64_t{7}, uint64_t{12345}}) {
      SCOPED_TRACE(::testing::Message()
                   << "r " << r << " seed " << seed << ", junction " << junction);
      const std::vector<ArcRange> arcs = Ranges(Cut(chain, seed, options));
      ASSERT_FALSE(arcs.empty());
      EXPECT_LE(arcs.size(), 2u);
      EXPECT_EQ(arcs[0].first, 0u);
      EXPECT_LE(std::abs(static_cast<double>(arcs[0].last) - junction), ambiguous)
          << "first arc ends at " << arcs[0].last;
    }
  }
}

TEST(CutArcs, TheSameSeedGivesTheSameMarks) {
  // A wavy chain that the trials cut into several arcs, so that the random choices matter.
  Chain chain;
  for (int i = 0; i < 400; ++i) {
    const double t = i * 0.5;
    chain.Add(100 + t, 100 + 12 * std::sin(t / 9) + 0.4 * std::sin(2.1 * i));
  }
  for (const uint64_t seed : {kSeed, uint64_t{1}, uint64_t{0xdeadbeef}}) {
    int first_count = -1, second_count = -1;
    const std::vector<uint8_t> first = Cut(chain, seed, {}, &first_count);
    const std::vector<uint8_t> second = Cut(chain, seed, {}, &second_count);
    EXPECT_GT(first_count, 1) << "seed " << seed;
    EXPECT_EQ(first_count, second_count) << "seed " << seed;
    EXPECT_EQ(first, second) << "seed " << seed;
  }
}

TEST(CutArcs, ArcsAreLongEnoughAndLieOnTheirChain) {
  // Every arc of the wavy chain holds at least min_edgels edgels, all within the tolerance of
  // the circle fitted to them (the refit that CutArcs keeps, or the trial circle: both are
  // within the tolerance, so the Kasa fit is within twice of it at worst).
  const ArcFitOptions options;
  Chain chain;
  for (int i = 0; i < 400; ++i) {
    const double t = i * 0.5;
    chain.Add(100 + t, 100 + 12 * std::sin(t / 9) + 0.4 * std::sin(2.1 * i));
  }
  const std::vector<ArcRange> arcs = Ranges(Cut(chain, kSeed, options));
  ASSERT_FALSE(arcs.empty());
  for (const ArcRange& a : arcs) {
    const uint32_t n = a.last - a.first + 1;
    EXPECT_GE(n, static_cast<uint32_t>(options.min_edgels));
    Circle c;
    ASSERT_TRUE(FitCircleKasa(std::span<const float>(chain.x).subspan(a.first, n),
                              std::span<const float>(chain.y).subspan(a.first, n), c));
    for (uint32_t i = a.first; i <= a.last; ++i) {
      const double d = std::abs(std::hypot(chain.x[i] - c.cx, chain.y[i] - c.cy) - c.r);
      EXPECT_LE(d, 2 * options.tolerance_px)
          << "edgel " << i << " of [" << a.first << ", " << a.last << "]";
    }
  }
}

}  // namespace
}  // namespace gestalt
