// Tests of the ellipse stage (engine/ellipses.h) through the whole low-level stage
// (RunLowLevelSerial) on images drawn here with cv::ellipse, antialiased, on a uniform
// background: filled ellipses over axis ratios and orientations, with and without a mild blur,
// found once and to a fraction of a pixel; outlines (one ellipse at the stroke's centre line, or
// its edges with EllipseOptions::stroke_centres off); a half-hidden ellipse; a
// circle; two concentric ellipses; and nothing on flat and noise images.
//
// The reference for every accuracy check is the boundary as drawn, measured on the image
// itself (DrawnBoundaries): cv::ellipse does not put the edge of an antialiased filled ellipse
// at its nominal axes (see DrawnEllipse.AntialiasedFillIsLargerThanNominal).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/low_level.h"
#include "kernels/conic_fit.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::ViewOfMat;

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180;
const cv::Size kVga(640, 480);
constexpr uint8_t kBackground = 200;
constexpr uint8_t kForeground = 50;
// cv::ellipse takes the centre and axes in fixed point with this many fractional bits. It
// rounds the angle to whole degrees (an angle of 17.4 draws the image of 17), so every angle
// here is a whole number of degrees.
constexpr int kShift = 8;
// A filled ellipse: one edge, at its boundary. A positive thickness draws an outline.
constexpr int kFilled = cv::FILLED;

std::string Str(const Ellipse& e) {
  std::ostringstream os;
  os << "(" << e.cx << ", " << e.cy << ") " << e.a << " x " << e.b << " at " << e.angle / kDegree
     << " deg";
  return os.str();
}

void DrawEllipse(cv::Mat& image, const Ellipse& e, uint8_t grey, int thickness) {
  const double s = 1 << kShift;
  cv::ellipse(
      image,
      cv::Point(static_cast<int>(std::lround(e.cx * s)), static_cast<int>(std::lround(e.cy * s))),
      cv::Size(static_cast<int>(std::lround(e.a * s)), static_cast<int>(std::lround(e.b * s))),
      std::round(e.angle / kDegree), 0, 360, cv::Scalar(grey), thickness, cv::LINE_AA, kShift);
}

cv::Mat EllipseImage(const Ellipse& e, int thickness, double blur_sigma) {
  cv::Mat image = testing::FlatImage(kVga, kBackground);
  DrawEllipse(image, e, kForeground, thickness);
  if (blur_sigma > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), blur_sigma);
  return image;
}

// --- The drawn boundary ---

double Bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int px, int py) {
    return static_cast<double>(
        image.at<uint8_t>(std::clamp(py, 0, image.rows - 1), std::clamp(px, 0, image.cols - 1)));
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// The boundaries of `nominal` drawn alone (unblurred): along 360 rays from its centre, the
// points where the image crosses the grey halfway between background and foreground -- the
// boundary of an area-sampled shape -- fitted with the direct ellipse fit, innermost first.
// A filled ellipse has one boundary; an outline two, its inner and outer edge: the first and
// the last crossing along the ray (the antialiased 2-px stroke is not dark enough at some
// pixels, where its middle comes back above mid grey for a few hundredths of a pixel).
std::vector<Ellipse> DrawnBoundaries(const Ellipse& nominal, int thickness) {
  const cv::Mat image = EllipseImage(nominal, thickness, 0);
  const double level = 0.5 * (kBackground + kForeground);
  const bool filled = thickness == kFilled;
  std::vector<float> xs[2], ys[2];
  constexpr int kRays = 360;
  constexpr double kStepPx = 0.01;
  const double c = std::cos(nominal.angle), s = std::sin(nominal.angle);
  for (int k = 0; k < kRays; ++k) {
    const double t = 2 * kPi * k / kRays;
    const double u = nominal.a * std::cos(t), v = nominal.b * std::sin(t);
    const double px = c * u - s * v, py = s * u + c * v;
    const double len = std::hypot(px, py), dx = px / len, dy = py / len;
    std::vector<double> crossings;
    double prev = Bilinear(image, nominal.cx, nominal.cy) - level;
    for (double r = kStepPx; r < 1.5 * len + 4; r += kStepPx) {
      const double cur = Bilinear(image, nominal.cx + dx * r, nominal.cy + dy * r) - level;
      if ((prev < 0) != (cur < 0)) crossings.push_back(r - kStepPx + kStepPx * prev / (prev - cur));
      prev = cur;
    }
    if (filled) {
      EXPECT_EQ(crossings.size(), 1u) << "ray " << k << " of " << Str(nominal);
    } else {
      EXPECT_GE(crossings.size(), 2u) << "ray " << k << " of " << Str(nominal);
    }
    if (crossings.empty()) continue;
    const double at[2] = {crossings.front(), crossings.back()};
    for (int i = 0; i < (filled ? 1 : 2); ++i) {
      xs[i].push_back(static_cast<float>(nominal.cx + dx * at[i]));
      ys[i].push_back(static_cast<float>(nominal.cy + dy * at[i]));
    }
  }
  std::vector<Ellipse> out(filled ? 1 : 2);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(FitEllipseDirect(xs[i], ys[i], out[i]))
        << "boundary " << i << " of " << Str(nominal);
  }
  return out;
}

// Difference of two axis angles modulo pi, in [0, pi / 2].
double AngleDifference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

struct Tolerance {
  double centre_px, axis_px, angle;
};

// Centre within centre_px (distance), both semi-axes within axis_px, and the axis direction
// within `angle` unless `want` is (nearly) a circle, whose direction is arbitrary.
bool Matches(const Ellipse& got, const Ellipse& want, const Tolerance& tol) {
  if (std::hypot(got.cx - want.cx, got.cy - want.cy) > tol.centre_px) return false;
  if (std::abs(got.a - want.a) > tol.axis_px || std::abs(got.b - want.b) > tol.axis_px) {
    return false;
  }
  return want.b >= 0.95 * want.a || AngleDifference(got.angle, want.angle) <= tol.angle;
}

std::vector<Ellipse> Unmasked(const LowLevelFrame& frame) {
  std::vector<Ellipse> out;
  const EllipseStore& es = frame.ellipses();
  for (uint32_t i = 0; i < es.Size(); ++i) {
    if (es.reported(EllipseId(i))) out.push_back(es.ellipse(EllipseId(i)));
  }
  return out;
}

// The unmasked cap candidates (EllipseOptions::cap_partial), for the cylinders alone.
std::vector<Ellipse> CapCandidates(const LowLevelFrame& frame) {
  std::vector<Ellipse> out;
  const EllipseStore& es = frame.ellipses();
  for (uint32_t i = 0; i < es.Size(); ++i) {
    const EllipseId id(i);
    if (!es.masked_by(id).valid() && es.cap_only(id)) out.push_back(es.ellipse(id));
  }
  return out;
}

std::string Describe(const std::vector<Ellipse>& ellipses) {
  std::string s = std::to_string(ellipses.size()) + " unmasked:";
  for (const Ellipse& e : ellipses) s += "\n  " + Str(e);
  return s;
}

int CountMatches(const std::vector<Ellipse>& found, const Ellipse& want, const Tolerance& tol) {
  return static_cast<int>(std::count_if(found.begin(), found.end(),
                                        [&](const Ellipse& e) { return Matches(e, want, tol); }));
}

LowLevelFrame Detect(const cv::Mat& gray, const LowLevelOptions& options = {}) {
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(gray), options, frame);
  return frame;
}

// Semi-major axis of the drawn ellipses and a centre off the pixel grid.
constexpr double kSemiMajorPx = 80;
constexpr double kCx = 320.3, kCy = 240.6;

// --- The reference itself ---

TEST(DrawnEllipse, AntialiasedFillIsLargerThanNominal) {
  // Measured with OpenCV 4.6: the mid-grey contour of an antialiased filled cv::ellipse lies
  // about 0.6 px outside the nominal axes (0.61 at r = 80, 0.63 at r = 20), and the sum of the
  // pixels' coverage gives the same radius: the antialiased fill widens the shape by about
  // half a pixel (the inscribed polygon of 5-degree steps takes back less than 0.1 px). So the
  // tests below compare with the boundary measured on the image, not with the nominal axes;
  // this test pins the size of the difference so that a change of the drawing shows up here.
  constexpr double kMinBiasPx = 0.3, kMaxBiasPx = 0.9;
  for (const double r : {20.0, 50.0, 80.0}) {
    const Ellipse nominal{kCx, kCy, r, r, 0};
    const std::vector<Ellipse> drawn = DrawnBoundaries(nominal, kFilled);
    ASSERT_EQ(drawn.size(), 1u);
    SCOPED_TRACE(::testing::Message() << "r " << r << ", drawn " << Str(drawn[0]));
    EXPECT_NEAR(drawn[0].cx, kCx, 0.05);
    EXPECT_NEAR(drawn[0].cy, kCy, 0.05);
    EXPECT_GE(drawn[0].b - r, kMinBiasPx);
    EXPECT_LE(drawn[0].a - r, kMaxBiasPx);
    const cv::Mat image = EllipseImage(nominal, kFilled, 0);
    double coverage = 0;
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        coverage += (kBackground - image.at<uint8_t>(y, x)) /
                    static_cast<double>(kBackground - kForeground);
      }
    }
    EXPECT_NEAR(std::sqrt(coverage / kPi), 0.5 * (drawn[0].a + drawn[0].b), 0.05);
  }
}

// --- Filled ellipses: one edge each ---

struct DrawnCase {
  double ratio;      // b / a
  int angle_degree;  // of the major axis, from +x toward +y
  double blur_sigma;
};

void PrintTo(const DrawnCase& c, std::ostream* os) {
  *os << "b/a " << c.ratio << " at " << c.angle_degree << " deg, blur " << c.blur_sigma;
}

std::string CaseName(const ::testing::TestParamInfo<DrawnCase>& info) {
  const DrawnCase& c = info.param;
  return "Ratio" + std::to_string(static_cast<int>(std::lround(c.ratio * 100))) + "Angle" +
         std::to_string(c.angle_degree) + (c.blur_sigma > 0 ? "Blurred" : "Sharp");
}

std::vector<DrawnCase> DrawnCases() {
  std::vector<DrawnCase> cases;
  for (const double sigma : {0.0, 1.0}) {
    for (const double ratio : {1.0, 0.6, 0.35, 0.2}) {
      for (const int angle : {0, 17, 45, 90, 133}) cases.push_back({ratio, angle, sigma});
    }
  }
  return cases;
}

// The detector's promise on a clean edge: the ellipse of the drawn boundary to half a pixel
// and one degree.
constexpr Tolerance kFilledTolerance{0.5, 0.5, 1.0 * kDegree};

class FilledEllipseTest : public ::testing::TestWithParam<DrawnCase> {};

TEST_P(FilledEllipseTest, FoundOnceAtTheDrawnBoundary) {
  const DrawnCase& c = GetParam();
  const Ellipse nominal{kCx, kCy, kSemiMajorPx, kSemiMajorPx * c.ratio, c.angle_degree * kDegree};
  const Ellipse drawn = DrawnBoundaries(nominal, kFilled).at(0);
  const LowLevelFrame frame = Detect(EllipseImage(nominal, kFilled, c.blur_sigma));
  const std::vector<Ellipse> found = Unmasked(frame);
  SCOPED_TRACE("drawn boundary " + Str(drawn) + "; " + Describe(found));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(Matches(found[0], drawn, kFilledTolerance));
  EXPECT_EQ(frame.summary().ellipses.ellipses, 1u);
}

INSTANTIATE_TEST_SUITE_P(RunLowLevelSerial, FilledEllipseTest, ::testing::ValuesIn(DrawnCases()),
                         CaseName);

// --- Outlines: a stroke with two edges ---

// An outline of thickness 2 is a bar with two edges 2 px + the antialiasing apart: the inner
// and the outer boundary are both ellipses. Near each other, the gradient operator (and the
// blur) sees both edges at once, which pushes the maxima apart by up to a pixel where the
// flat ellipse curves most; the tolerance on the axes is wider than for a single edge.
constexpr int kOutlineThickness = 2;
constexpr Tolerance kOutlineTolerance{0.5, 1.25, 1.0 * kDegree};
// The stroke's centre line (EllipseOptions::stroke_centres) is fitted to midpoints between
// the two edges, which the smoothing pushes apart symmetrically: it comes out as close to the
// middle of the drawn boundaries as a single edge does to its boundary.
constexpr Tolerance kCentreLineTolerance{0.5, 0.5, 1.0 * kDegree};
// A disc's rim beside a halo: the halo's edge, 2.5 px out, pulls the blurred rim a little.
constexpr Tolerance kHaloTolerance{0.5, 0.6, 2.0 * kDegree};

// The middle of the inner and the outer boundary: where the drawn ring is.
Ellipse CentreLine(const Ellipse& inner, const Ellipse& outer) {
  return {0.5 * (inner.cx + outer.cx), 0.5 * (inner.cy + outer.cy), 0.5 * (inner.a + outer.a),
          0.5 * (inner.b + outer.b), outer.angle};
}

LowLevelFrame DetectWithStrokeCentres(const cv::Mat& gray, bool stroke_centres) {
  LowLevelOptions options;
  options.ellipses.stroke_centres = stroke_centres;
  return Detect(gray, options);
}

class OutlineEllipseTest : public ::testing::TestWithParam<DrawnCase> {};

// The default: a drawn ring is one ellipse, at the middle of its stroke (the other edge's
// ellipse, refitted the same way, is masked as its duplicate).
TEST_P(OutlineEllipseTest, FoundOnceAtItsCentreLine) {
  const DrawnCase& c = GetParam();
  const Ellipse nominal{kCx, kCy, kSemiMajorPx, kSemiMajorPx * c.ratio, c.angle_degree * kDegree};
  const std::vector<Ellipse> drawn = DrawnBoundaries(nominal, kOutlineThickness);
  ASSERT_EQ(drawn.size(), 2u);
  const Ellipse centre = CentreLine(drawn[0], drawn[1]);
  const std::vector<Ellipse> found = Unmasked(
      DetectWithStrokeCentres(EllipseImage(nominal, kOutlineThickness, c.blur_sigma), true));
  SCOPED_TRACE("centre line " + Str(centre) + "; " + Describe(found));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(Matches(found[0], centre, kCentreLineTolerance));
}

// With stroke_centres off, the stage reports edges: the inner one, the outer one or both.
TEST_P(OutlineEllipseTest, FoundAtItsEdgesWithoutStrokeCentres) {
  const DrawnCase& c = GetParam();
  const Ellipse nominal{kCx, kCy, kSemiMajorPx, kSemiMajorPx * c.ratio, c.angle_degree * kDegree};
  const std::vector<Ellipse> drawn = DrawnBoundaries(nominal, kOutlineThickness);
  ASSERT_EQ(drawn.size(), 2u);
  const Ellipse& inner = drawn[0];
  const Ellipse& outer = drawn[1];
  const std::vector<Ellipse> found = Unmasked(
      DetectWithStrokeCentres(EllipseImage(nominal, kOutlineThickness, c.blur_sigma), false));
  SCOPED_TRACE("inner " + Str(inner) + ", outer " + Str(outer) + "; " + Describe(found));
  // One edge may mask the other as a near-duplicate (engine/ellipses.h, duplicate_fraction;
  // which one depends on the ranking), but at least one is found and neither twice.
  EXPECT_FALSE(found.empty());
  EXPECT_LE(found.size(), 2u);
  EXPECT_LE(CountMatches(found, outer, kOutlineTolerance), 1);
  EXPECT_LE(CountMatches(found, inner, kOutlineTolerance), 1);
  for (const Ellipse& e : found) {
    EXPECT_TRUE(Matches(e, inner, kOutlineTolerance) || Matches(e, outer, kOutlineTolerance))
        << "not an edge of the outline: " << Str(e);
  }
}

INSTANTIATE_TEST_SUITE_P(RunLowLevelSerial, OutlineEllipseTest, ::testing::ValuesIn(DrawnCases()),
                         CaseName);

// A dark disc with a light halo 2.5 px wide on a mid-grey ground: the rim and the halo's
// outer edge have opposite polarities, like a stroke's two edges, but the rim steps 220 grey
// levels and the halo's edge 90, so the disc keeps its rim (EllipseOptions::stroke_centres
// pairs only edges whose steps are within a factor 2). Faint squares elsewhere lower the
// image-derived hysteresis thresholds, so that the halo's weaker edge is an edge at all.
TEST(RunLowLevelSerial, HaloedDiscKeepsItsRim) {
  const Ellipse disc{kCx, kCy, 40, 30, 20 * kDegree};
  const Ellipse halo{kCx, kCy, 42.5, 32.5, 20 * kDegree};
  const Ellipse rim = DrawnBoundaries(disc, kFilled).at(0);
  cv::Mat image = testing::FlatImage(kVga, 150);
  for (int k = 0; k < 6; ++k) {
    cv::rectangle(image, cv::Rect(40 + 95 * k, 40, 40, 40), cv::Scalar(170), cv::FILLED);
    cv::rectangle(image, cv::Rect(40 + 95 * k, 400, 40, 40), cv::Scalar(130), cv::FILLED);
  }
  DrawEllipse(image, halo, 240, kFilled);
  DrawEllipse(image, disc, 20, kFilled);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  const std::vector<Ellipse> found = Unmasked(Detect(image));
  SCOPED_TRACE("rim " + Str(rim) + "; " + Describe(found));
  EXPECT_EQ(CountMatches(found, rim, kHaloTolerance), 1);
}

// --- Acceptance: edge support standing in for the arcs' coverage ---

// A rim cut into pieces (a pole in front of a round sign) gives arcs on part of it, while its
// edge pixels still follow the whole ellipse: with edge support of 0.75 or more over 100 px,
// 35 % of arc coverage makes a whole ellipse (EllipseOptions::edge_confirmed_support).
TEST(AcceptEllipse, EdgeSupportStandsInForArcCoverage) {
  const EllipseOptions o;
  // Whole by the arcs' coverage, as the reference asks (2.6).
  EXPECT_TRUE(AcceptEllipse(0.8f, 0.7f, 300, false, o).whole);
  // 40 % of arcs, under the partial test's 45 %: whole only through the edge map.
  const EllipseAcceptance cut = AcceptEllipse(0.9f, 0.4f, 300, false, o);
  EXPECT_TRUE(cut.whole);
  EXPECT_FALSE(cut.partial);
  EXPECT_FALSE(AcceptEllipse(0.74f, 0.4f, 300, false, o).whole);  // support short of 0.75
  EXPECT_FALSE(AcceptEllipse(0.9f, 0.3f, 300, false, o).whole);   // too little arc to fit
  EXPECT_FALSE(AcceptEllipse(0.9f, 0.4f, 90, false, o).whole);    // under 100 supported px
  EllipseOptions off = o;
  off.edge_confirmed_support = 2;
  const EllipseAcceptance without = AcceptEllipse(0.9f, 0.4f, 300, false, off);
  EXPECT_FALSE(without.whole);
  EXPECT_FALSE(without.partial);
  EXPECT_TRUE(without.cap);  // what it was before: a cap candidate
  // The partial and cap tests are unchanged.
  EXPECT_TRUE(AcceptEllipse(0.5f, 0.5f, 120, false, o).partial);
  EXPECT_FALSE(AcceptEllipse(0.5f, 0.5f, 90, false, o).partial);
  EXPECT_TRUE(AcceptEllipse(0.4f, 0.4f, 45, false, o).cap);
  EXPECT_FALSE(AcceptEllipse(0.4f, 0.4f, 35, false, o).cap);
  EXPECT_TRUE(AcceptEllipse(0.4f, 0.4f, 35, true, o).cap);  // a strip needs 30 px
}

// --- Partly hidden, circles, nested ---

// A hidden part costs accuracy: the fit sees only the visible arcs.
constexpr Tolerance kOccludedTolerance{2.0, 3.0, 3.0 * kDegree};

struct Occlusion {
  std::string name;
  cv::Rect2d cover;  // filled over the ellipse
  uint8_t grey;
};

void PrintTo(const Occlusion& o, std::ostream* os) { *os << o.name; }

class OccludedEllipseTest : public ::testing::TestWithParam<Occlusion> {};

TEST_P(OccludedEllipseTest, HalfHiddenEllipseIsFound) {
  // An 80 x 48 ellipse at 30 degrees, a rectangle over the half beyond a line 5 px past its
  // centre: a little more than half of its perimeter (over 180 degrees of it) stays visible.
  const Occlusion& o = GetParam();
  const Ellipse nominal{kCx, kCy, 80, 48, 30 * kDegree};
  const Ellipse drawn = DrawnBoundaries(nominal, kFilled).at(0);
  cv::Mat image = testing::FlatImage(kVga, kBackground);
  DrawEllipse(image, nominal, kForeground, kFilled);
  testing::FillPolygon(image,
                       {{o.cover.x, o.cover.y},
                        {o.cover.x + o.cover.width, o.cover.y},
                        {o.cover.x + o.cover.width, o.cover.y + o.cover.height},
                        {o.cover.x, o.cover.y + o.cover.height}},
                       o.grey);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  const std::vector<Ellipse> found = Unmasked(Detect(image));
  SCOPED_TRACE("drawn boundary " + Str(drawn) + "; " + Describe(found));
  EXPECT_EQ(CountMatches(found, drawn, kOccludedTolerance), 1);
}

INSTANTIATE_TEST_SUITE_P(
    RunLowLevelSerial, OccludedEllipseTest,
    ::testing::Values(Occlusion{"RightHalfBackground", {kCx + 5, 0, 640, 480}, kBackground},
                      Occlusion{"RightHalfGrey", {kCx + 5, 0, 640, 480}, 120},
                      Occlusion{"BottomHalfBackground", {0, kCy + 5, 640, 480}, kBackground},
                      Occlusion{"BottomHalfDark", {0, kCy + 5, 640, 480}, 10}),
    [](const ::testing::TestParamInfo<Occlusion>& p) { return p.param.name; });

// A small disc with the left part of its outline hidden: the visible 0.55 of the rim is 47 px
// of edge, below the partial test's 100 px, so it is no reported ellipse -- but it is a cap
// candidate (EllipseOptions::cap_partial), as a small drum's near cap is for the cylinders.
TEST(RunLowLevelSerial, SmallHalfHiddenDiscIsACapCandidateOnly) {
  const Ellipse nominal{kCx, kCy, 15, 12, 20 * kDegree};
  const Ellipse drawn = DrawnBoundaries(nominal, kFilled).at(0);
  cv::Mat image = testing::FlatImage(kVga, kBackground);
  DrawEllipse(image, nominal, kForeground, kFilled);
  testing::FillPolygon(image, {{0, 0}, {kCx - 2, 0}, {kCx - 2, 480}, {0, 480}}, 120);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  const LowLevelFrame frame = Detect(image);
  SCOPED_TRACE("drawn boundary " + Str(drawn) + "; reported " + Describe(Unmasked(frame)) +
               "; caps " + Describe(CapCandidates(frame)));
  // A small, nearly round ellipse seen over half its rim: the axis direction is loose.
  constexpr Tolerance kCapTolerance{2.0, 2.0, 10 * kDegree};
  EXPECT_EQ(CountMatches(Unmasked(frame), drawn, kCapTolerance), 0);
  EXPECT_EQ(CountMatches(CapCandidates(frame), drawn, kCapTolerance), 1);
  // Off, there is no cap candidate, and the reported ellipses are the same.
  LowLevelOptions off;
  off.ellipses.cap_partial = 0;
  LowLevelFrame without;
  RunLowLevelSerial(ViewOfMat(image), off, without);
  EXPECT_TRUE(CapCandidates(without).empty());
  EXPECT_EQ(Describe(Unmasked(without)), Describe(Unmasked(frame)));
}

// A short lying drum, as the rendered scenes show one: a dark body between a far cap (hidden
// but for its outer rim) and a lighter near cap a few pixels on. Greedy growth from one cap's
// rim takes in the other's beside it and the pair fails the fit test; the seed rim alone is
// then a cap candidate (EllipseOptions::cap_seed_retry). Here it is the far cap's.
TEST(RunLowLevelSerial, DrumNearCapIsACapCandidateThroughTheSeedArc) {
  const Ellipse near_cap{kCx, kCy, 13, 10.5, 110 * kDegree};
  const Ellipse far_cap{kCx - 10, kCy - 4, 13, 10.5, 110 * kDegree};
  cv::Mat image = testing::FlatImage(kVga, kBackground);
  std::vector<cv::Point2d> body;
  for (const Ellipse& e : {near_cap, far_cap}) {
    const double c = std::cos(e.angle), s = std::sin(e.angle);
    for (int k = 0; k < 64; ++k) {
      const double t = 2 * std::numbers::pi * k / 64;
      body.push_back({e.cx + e.a * std::cos(t) * c - e.b * std::sin(t) * s,
                      e.cy + e.a * std::cos(t) * s + e.b * std::sin(t) * c});
    }
  }
  std::vector<cv::Point2f> pts(body.begin(), body.end()), hull;
  cv::convexHull(pts, hull);
  testing::FillPolygon(image, std::vector<cv::Point2d>(hull.begin(), hull.end()), 60);
  DrawEllipse(image, near_cap, 150, kFilled);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  constexpr Tolerance kCapTolerance{2.0, 2.0, 20 * kDegree};
  const Ellipse drawn = DrawnBoundaries(near_cap, kFilled).at(0);
  const auto on_a_cap = [&](const std::vector<Ellipse>& found) {
    return CountMatches(found, drawn, kCapTolerance) + CountMatches(found, far_cap, kCapTolerance);
  };
  const LowLevelFrame frame = Detect(image);
  LowLevelOptions no_retry;
  no_retry.ellipses.cap_seed_retry = false;
  LowLevelFrame without;
  RunLowLevelSerial(ViewOfMat(image), no_retry, without);
  SCOPED_TRACE("near cap " + Str(drawn) + "; reported " + Describe(Unmasked(frame)) + "; caps " +
               Describe(CapCandidates(frame)) + "; caps without the retry " +
               Describe(CapCandidates(without)));
  EXPECT_EQ(on_a_cap(CapCandidates(frame)), 1);
  EXPECT_EQ(on_a_cap(CapCandidates(without)), 0);
  EXPECT_EQ(Describe(Unmasked(without)), Describe(Unmasked(frame)));
}

// The flat top of a standing cylinder seen from low: a light strip 4 px high over a darker
// body. Its rims curve too little for arcs; with EllipseOptions::strips the two lines along
// them propose it. A long thin bar is flatter than any cap and proposes nothing.
TEST(RunLowLevelSerial, FlatCapIsAStripOfTwoLines) {
  const Ellipse top{kCx, kCy, 11, 1.7, 3 * kDegree};
  // Greys as the rendered scenes show one: a mid-grey floor, a lit top, a darker body.
  cv::Mat image = testing::FlatImage(kVga, 120);
  const double c = std::cos(top.angle), s = std::sin(top.angle);
  const double depth = 50;  // body height, px
  testing::FillPolygon(image,
                       {{top.cx - top.a * c, top.cy - top.a * s},
                        {top.cx + top.a * c, top.cy + top.a * s},
                        {top.cx + top.a * c - depth * s, top.cy + top.a * s + depth * c},
                        {top.cx - top.a * c - depth * s, top.cy - top.a * s + depth * c}},
                       60);
  DrawEllipse(image, top, 220, kFilled);
  // A bar of the same height, 100 px long, elsewhere in the image.
  testing::FillPolygon(image, {{100, 400}, {200, 400}, {200, 404}, {100, 404}}, 60);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  LowLevelOptions strips;
  strips.ellipses.strips = true;
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(image), strips, frame);
  LowLevelOptions off;
  off.ellipses.strips = false;
  LowLevelFrame without;
  RunLowLevelSerial(ViewOfMat(image), off, without);
  SCOPED_TRACE("top " + Str(top) + "; caps " + Describe(CapCandidates(frame)) +
               "; caps without strips " + Describe(CapCandidates(without)));
  // b and the centre from the two rims' edges (the antialiased fill's boundary lies about half
  // a pixel out); a from the lines' reach, which is coarser.
  constexpr Tolerance kStripTolerance{0.75, 1.5, 3 * kDegree};
  EXPECT_EQ(CountMatches(CapCandidates(frame), top, kStripTolerance), 1);
  EXPECT_EQ(CountMatches(CapCandidates(without), top, kStripTolerance), 0);
  EXPECT_GE(frame.summary().ellipses.strips, 1u);
  const Ellipse drawn = DrawnBoundaries(top, kFilled).at(0);
  for (const Ellipse& e : CapCandidates(frame)) {
    EXPECT_LT(std::abs(e.cy - top.cy), 5) << "a strip on the bar: " << Str(e);
    EXPECT_NEAR(e.b, drawn.b, 0.3) << "drawn boundary " << Str(drawn);
  }
  // Reported only when asked for; the arcs' ellipses stay the same either way.
  EXPECT_EQ(Describe(Unmasked(without)), Describe(Unmasked(frame)));
  strips.ellipses.strips_reported = true;
  LowLevelFrame reported;
  RunLowLevelSerial(ViewOfMat(image), strips, reported);
  EXPECT_EQ(CountMatches(Unmasked(reported), top, kStripTolerance), 1);
}

TEST(RunLowLevelSerial, CircleIsFound) {
  const Ellipse nominal{300.7, 210.2, 50, 50, 0};
  const Ellipse drawn = DrawnBoundaries(nominal, kFilled).at(0);
  for (const double sigma : {0.0, 1.0}) {
    const std::vector<Ellipse> found = Unmasked(Detect(EllipseImage(nominal, kFilled, sigma)));
    SCOPED_TRACE("blur " + std::to_string(sigma) + ", drawn " + Str(drawn) + "; " +
                 Describe(found));
    ASSERT_EQ(found.size(), 1u);
    EXPECT_TRUE(Matches(found[0], drawn, kFilledTolerance));
    EXPECT_LE(found[0].a - found[0].b, 0.1);  // a circle, not just any ellipse
  }
}

TEST(RunLowLevelSerial, ConcentricEllipsesAreBothFound) {
  // A ring: an outer ellipse of one grey with an inner one of another over it, same centre and
  // angle. Two edges, far enough apart to be two ellipses, neither masking the other.
  const Ellipse outer{kCx, kCy, 90, 60, 25 * kDegree};
  const Ellipse inner{kCx, kCy, 50, 30, 25 * kDegree};
  // Each boundary as drawn alone: cv::ellipse blends its antialiased edge with what is below,
  // so the mid-grey contour between the two fills is where it is on the background.
  const Ellipse drawn_outer = DrawnBoundaries(outer, kFilled).at(0);
  const Ellipse drawn_inner = DrawnBoundaries(inner, kFilled).at(0);
  for (const double sigma : {0.0, 1.0}) {
    cv::Mat image = testing::FlatImage(kVga, kBackground);
    DrawEllipse(image, outer, 120, kFilled);
    DrawEllipse(image, inner, 40, kFilled);
    if (sigma > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), sigma);
    const std::vector<Ellipse> found = Unmasked(Detect(image));
    SCOPED_TRACE("blur " + std::to_string(sigma) + ", drawn " + Str(drawn_outer) + " and " +
                 Str(drawn_inner) + "; " + Describe(found));
    EXPECT_EQ(found.size(), 2u);
    EXPECT_EQ(CountMatches(found, drawn_outer, kFilledTolerance), 1);
    EXPECT_EQ(CountMatches(found, drawn_inner, kFilledTolerance), 1);
  }
}

// --- Nothing to find ---

TEST(RunLowLevelSerial, FlatImageGivesNoArcsAndNoEllipses) {
  for (const int grey : {0, 128, 255}) {
    const LowLevelFrame frame = Detect(testing::FlatImage(kVga, static_cast<uint8_t>(grey)));
    EXPECT_EQ(frame.arcs().Size(), 0u) << "grey " << grey;
    EXPECT_EQ(frame.ellipses().Size(), 0u) << "grey " << grey;
    EXPECT_EQ(frame.summary().ellipses.ellipses, 0u);
  }
}

TEST(RunLowLevelSerial, UniformNoiseGivesNoEllipse) {
  // Pixels uniform in [0, 256), and in a narrow band around mid grey. The edge thresholds
  // follow the measured noise, so fine-grained noise leaves no edgels at all.
  for (const auto& [lo, hi] : {std::pair{0, 256}, std::pair{108, 148}}) {
    cv::Mat image(kVga, CV_8UC1);
    cv::RNG rng(12345);
    rng.fill(image, cv::RNG::UNIFORM, lo, hi);
    const LowLevelFrame frame = Detect(image);
    EXPECT_TRUE(Unmasked(frame).empty())
        << "noise in [" << lo << ", " << hi << "): " << Describe(Unmasked(frame));
  }
}

TEST(RunLowLevelSerial, BlockNoiseGivesArcsButNoEllipse) {
  // Uniform noise in blocks of 8 and 16 px (nearest-neighbour upscaling): strong edges
  // everywhere, tens of thousands of edgels and arcs at the blocks' rounded corners, but no
  // curve that closes into an ellipse.
  for (const int cell : {8, 16}) {
    cv::Mat blocks(kVga.height / cell, kVga.width / cell, CV_8UC1), image;
    cv::RNG rng(12345);
    rng.fill(blocks, cv::RNG::UNIFORM, 0, 256);
    cv::resize(blocks, image, kVga, 0, 0, cv::INTER_NEAREST);
    const LowLevelFrame frame = Detect(image);
    EXPECT_GT(frame.summary().edgels, 10000u) << "cell " << cell;
    EXPECT_GT(frame.arcs().Size(), 0u) << "cell " << cell;  // the curve branch has work
    EXPECT_TRUE(Unmasked(frame).empty()) << "cell " << cell << ": " << Describe(Unmasked(frame));
  }
}

// A disc drawn without antialiasing: its whole rim is one closed chain, the arc sweeps a full
// turn, and (regression) the middle edgel half a turn from both ends once made the arc's sagitta
// zero, so closed circles gave no arc at all.
TEST(Ellipses, AnAliasedDiscIsOneClosedArcAndOneCircle) {
  cv::Mat image(300, 400, CV_8UC1, cv::Scalar(30));
  cv::circle(image, cv::Point(200, 150), 60, cv::Scalar(255), cv::FILLED, cv::LINE_8);
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(image), LowLevelOptions{}, frame);
  ASSERT_GE(frame.arcs().Size(), 1u);
  const std::vector<Ellipse> found = Unmasked(frame);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].cx, 200, 0.5);
  EXPECT_NEAR(found[0].cy, 150, 0.5);
  EXPECT_NEAR(found[0].a, 60, 1.0);
  EXPECT_NEAR(found[0].b, 60, 1.0);
}

}  // namespace
}  // namespace gestalt
