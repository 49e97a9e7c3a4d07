// Tests of the line kernels (kernels/lines.h): Douglas-Peucker splitting and the total least
// squares fit, on exact synthetic edgel chains.
#include "kernels/lines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace gestalt {
namespace {

// Exact float arithmetic on these small coordinates leaves only rounding of the fit.
constexpr float kFitTolerancePx = 1e-4f;

struct Chain {
  std::vector<float> x, y;
  void Add(float px, float py) {
    x.push_back(px);
    y.push_back(py);
  }
  // Points from (x0, y0) to (x1, y1) every `n` steps, the start point excluded when `skip_first`.
  void Segment(float x0, float y0, float x1, float y1, int n, bool skip_first) {
    for (int i = skip_first ? 1 : 0; i <= n; ++i) {
      const float t = static_cast<float>(i) / static_cast<float>(n);
      Add(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
    }
  }
};

std::vector<std::size_t> Breaks(const Chain& c, float tolerance) {
  std::vector<uint8_t> breaks(c.x.size(), 7);  // garbage: SplitChain must overwrite it
  SplitChain(c.x, c.y, tolerance, breaks);
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < breaks.size(); ++i) {
    if (breaks[i]) at.push_back(i);
  }
  return at;
}

using Indices = std::vector<std::size_t>;

TEST(SplitChain, StraightChainIsNotSplit) {
  Chain c;
  c.Segment(3, 4, 53, 29, 50, false);
  EXPECT_EQ(Breaks(c, 1.0f), (Indices{0, 50}));
}

TEST(SplitChain, LShapeSplitsAtTheCorner) {
  Chain c;
  c.Segment(10, 10, 40, 10, 30, false);  // edgels 0..30
  c.Segment(40, 10, 40, 30, 20, true);   // edgels 31..50
  EXPECT_EQ(Breaks(c, 1.0f), (Indices{0, 30, 50}));
}

TEST(SplitChain, DeviationWithinToleranceIsNotSplit) {
  // A zig-zag of amplitude 0.4 px about a straight line.
  Chain c;
  for (int i = 0; i <= 40; ++i) c.Add(static_cast<float>(i), i % 2 == 0 ? 0.4f : -0.4f);
  EXPECT_EQ(Breaks(c, 1.0f), (Indices{0, 40}));
  // With a tolerance below the amplitude it is split.
  EXPECT_GT(Breaks(c, 0.1f).size(), 2u);
}

TEST(SplitChain, ClosedSquareSplitsAtEveryCorner) {
  // First and last edgel coincide: the chord is degenerate and distances are taken from the
  // start point, so the far corner splits first, then each L at its corner.
  Chain c;
  c.Segment(0, 0, 10, 0, 10, false);
  c.Segment(10, 0, 10, 10, 10, true);
  c.Segment(10, 10, 0, 10, 10, true);
  c.Segment(0, 10, 0, 0, 10, true);
  EXPECT_EQ(Breaks(c, 1.0f), (Indices{0, 10, 20, 30, 40}));
}

TEST(SplitChain, ShortChainsMarkTheirEnds) {
  Chain one;
  one.Add(1, 1);
  EXPECT_EQ(Breaks(one, 1.0f), (Indices{0}));
  Chain two;
  two.Add(1, 1);
  two.Add(2, 1);
  EXPECT_EQ(Breaks(two, 1.0f), (Indices{0, 1}));
  Chain none;
  EXPECT_TRUE(Breaks(none, 1.0f).empty());
}

TEST(FitLineTls, ExactPointsGiveTheLine) {
  Chain c;
  c.Segment(1, 2, 41, 22, 40, false);
  const FittedLine f = FitLineTls(c.x, c.y);
  EXPECT_NEAR(f.x1, 1.0f, kFitTolerancePx);
  EXPECT_NEAR(f.y1, 2.0f, kFitTolerancePx);
  EXPECT_NEAR(f.x2, 41.0f, kFitTolerancePx);
  EXPECT_NEAR(f.y2, 22.0f, kFitTolerancePx);
  EXPECT_NEAR(f.rms, 0.0f, kFitTolerancePx);
}

TEST(FitLineTls, DirectionFollowsTheChain) {
  // Vertical, bottom to top: the start point is the first edgel, not the lower coordinate.
  Chain c;
  c.Segment(5, 30, 5, 10, 20, false);
  const FittedLine f = FitLineTls(c.x, c.y);
  EXPECT_NEAR(f.x1, 5.0f, kFitTolerancePx);
  EXPECT_NEAR(f.y1, 30.0f, kFitTolerancePx);
  EXPECT_NEAR(f.x2, 5.0f, kFitTolerancePx);
  EXPECT_NEAR(f.y2, 10.0f, kFitTolerancePx);
}

TEST(FitLineTls, EndPointsAreProjectionsAndRmsIsTheOffset) {
  // At every x one edgel 0.5 px above and one 0.5 px below y = 7: the fit is y = 7, rms 0.5,
  // and the end points are the first and last edgel dropped onto it.
  Chain c;
  for (int i = 0; i <= 20; ++i) {
    c.Add(static_cast<float>(i), 7.5f);
    c.Add(static_cast<float>(i), 6.5f);
  }
  const FittedLine f = FitLineTls(c.x, c.y);
  EXPECT_NEAR(f.y1, 7.0f, kFitTolerancePx);
  EXPECT_NEAR(f.y2, 7.0f, kFitTolerancePx);
  EXPECT_NEAR(f.x1, 0.0f, kFitTolerancePx);
  EXPECT_NEAR(f.x2, 20.0f, kFitTolerancePx);
  EXPECT_NEAR(f.rms, 0.5f, kFitTolerancePx);
}

TEST(FitLineTls, TwoPointsGiveTheirSegment) {
  const std::vector<float> x{2.5f, -4.0f}, y{1.0f, 9.0f};
  const FittedLine f = FitLineTls(x, y);
  EXPECT_NEAR(f.x1, 2.5f, kFitTolerancePx);
  EXPECT_NEAR(f.y1, 1.0f, kFitTolerancePx);
  EXPECT_NEAR(f.x2, -4.0f, kFitTolerancePx);
  EXPECT_NEAR(f.y2, 9.0f, kFitTolerancePx);
}

}  // namespace
}  // namespace gestalt
