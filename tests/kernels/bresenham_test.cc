// Tests of the dense Bresenham lines (kernels/bresenham.h) over seeded random origins and
// directions: the closed-form Occupies() is exactly the set of pixels StepPixels() draws (every
// pixel of a bounding box is checked), the drawn pixels form a 4-connected path without
// repeats, and two crossing dense lines always share a pixel.
#include "kernels/bresenham.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace gestalt {
namespace {

using Pixel = std::pair<int32_t, int32_t>;

constexpr double kPi = 3.14159265358979323846;
// Random lines per property; directions use the grouper's resolution (1024 units) as well as
// tiny components, so both long runs and frequent corner steps are covered.
constexpr int kRandomLines = 3000;

// The pixels of steps [0, n), in drawing order.
std::vector<Pixel> Drawn(const DenseLine& line, int64_t n) {
  std::vector<Pixel> out;
  for (int64_t k = 0; k < n; ++k) {
    int32_t xs[2], ys[2];
    const int count = line.StepPixels(k, xs, ys);
    EXPECT_TRUE(count == 1 || count == 2);
    EXPECT_TRUE(k > 0 || count == 1) << "step 0 has no corner pixel";
    for (int q = 0; q < count; ++q) out.emplace_back(xs[q], ys[q]);
  }
  return out;
}

struct RandomLine {
  DenseLine line;
  int32_t dx = 0, dy = 0;
  int64_t n = 0;
};

// A seeded random line: origin anywhere (negative too), direction not (0, 0).
RandomLine MakeRandomLine(std::mt19937_64& rng) {
  std::uniform_int_distribution<int32_t> origin(-300, 300);
  std::uniform_int_distribution<int> scale_pick(0, 3);
  const int32_t range = std::vector<int32_t>{1, 3, 20, 1024}[scale_pick(rng)];
  std::uniform_int_distribution<int32_t> comp(-range, range);
  RandomLine r;
  do {
    r.dx = comp(rng);
    r.dy = comp(rng);
  } while (r.dx == 0 && r.dy == 0);
  r.line = DenseLine::Make(origin(rng), origin(rng), r.dx, r.dy);
  r.n = std::uniform_int_distribution<int64_t>(0, 120)(rng);
  return r;
}

std::string Describe(const RandomLine& r) {
  return "origin (" + std::to_string(r.line.x0) + ", " + std::to_string(r.line.y0) + ") dir (" +
         std::to_string(r.dx) + ", " + std::to_string(r.dy) + ") n " + std::to_string(r.n);
}

TEST(DenseLine, MakeNormalisesTheDirection) {
  const DenseLine a = DenseLine::Make(5, 7, -3, 10);
  EXPECT_FALSE(a.x_major);
  EXPECT_EQ(a.dmaj, 10);
  EXPECT_EQ(a.dmin, 3);
  EXPECT_EQ(a.smaj, 1);
  EXPECT_EQ(a.smin, -1);
  const DenseLine h = DenseLine::Make(0, 0, -4, 0);
  EXPECT_TRUE(h.x_major);
  EXPECT_EQ(h.smaj, -1);
  EXPECT_EQ(h.smin, 0);
  const DenseLine diagonal = DenseLine::Make(0, 0, 2, -2);
  EXPECT_TRUE(diagonal.x_major);  // ties go to x
  EXPECT_EQ(diagonal.dmaj, diagonal.dmin);
}

TEST(DenseLine, StepZeroIsTheOrigin) {
  for (const auto& [dx, dy] : std::vector<Pixel>{{1, 0}, {0, -1}, {3, 7}, {-1024, 511}}) {
    const DenseLine line = DenseLine::Make(-4, 9, dx, dy);
    int32_t xs[2], ys[2];
    ASSERT_EQ(line.StepPixels(0, xs, ys), 1);
    EXPECT_EQ(xs[0], -4);
    EXPECT_EQ(ys[0], 9);
  }
}

TEST(DenseLine, AxisAndDiagonalLinesDrawTheExpectedPixels) {
  // Horizontal: a plain run. Diagonal: every step turns, so a corner pixel each time.
  EXPECT_EQ(Drawn(DenseLine::Make(2, 3, -5, 0), 4),
            (std::vector<Pixel>{{2, 3}, {1, 3}, {0, 3}, {-1, 3}}));
  EXPECT_EQ(Drawn(DenseLine::Make(0, 0, 0, 9), 3), (std::vector<Pixel>{{0, 0}, {0, 1}, {0, 2}}));
  EXPECT_EQ(Drawn(DenseLine::Make(0, 0, 1, 1), 3),
            (std::vector<Pixel>{{0, 0}, {0, 1}, {1, 1}, {1, 2}, {2, 2}}));
}

TEST(DenseLine, OccupiesIsExactlyTheSetOfStepPixels) {
  std::mt19937_64 rng(20240611);
  for (int t = 0; t < kRandomLines; ++t) {
    const RandomLine r = MakeRandomLine(rng);
    SCOPED_TRACE(Describe(r));
    const std::vector<Pixel> drawn = Drawn(r.line, r.n);
    const std::set<Pixel> set(drawn.begin(), drawn.end());
    // A box around everything the line could reach, with a margin of 3 px on each side.
    const int32_t reach = static_cast<int32_t>(r.n) + 3;
    const int32_t x_lo = r.line.x0 - reach, x_hi = r.line.x0 + reach;
    const int32_t y_lo = r.line.y0 - reach, y_hi = r.line.y0 + reach;
    for (const Pixel& p : set) {
      ASSERT_TRUE(p.first >= x_lo && p.first <= x_hi && p.second >= y_lo && p.second <= y_hi);
    }
    std::size_t occupied = 0;
    for (int32_t y = y_lo; y <= y_hi; ++y) {
      for (int32_t x = x_lo; x <= x_hi; ++x) {
        const bool expected = set.count({x, y}) != 0;
        const bool got = r.line.Occupies(x, y, r.n);
        if (got) ++occupied;
        ASSERT_EQ(got, expected) << "pixel (" << x << ", " << y << ")";
      }
    }
    EXPECT_EQ(occupied, set.size());
  }
}

TEST(DenseLine, OccupiesFollowsEveryPrefixOfTheGrowth) {
  // As a search line grows one step at a time, Occupies(.., drawn) must add exactly that step's
  // pixels: the index asks it about partially grown lines.
  std::mt19937_64 rng(77);
  for (int t = 0; t < 150; ++t) {
    RandomLine r = MakeRandomLine(rng);
    r.n = 40;
    SCOPED_TRACE(Describe(r));
    std::set<Pixel> so_far;
    for (int64_t k = 0; k <= r.n; ++k) {
      for (int32_t y = r.line.y0 - 42; y <= r.line.y0 + 42; ++y) {
        for (int32_t x = r.line.x0 - 42; x <= r.line.x0 + 42; ++x) {
          ASSERT_EQ(r.line.Occupies(x, y, k), so_far.count({x, y}) != 0)
              << "pixel (" << x << ", " << y << ") after " << k << " steps";
        }
      }
      int32_t xs[2], ys[2];
      const int count = r.line.StepPixels(k, xs, ys);
      for (int q = 0; q < count; ++q) so_far.insert({xs[q], ys[q]});
    }
  }
}

TEST(DenseLine, PixelsAreFourConnectedAndNeverRepeat) {
  std::mt19937_64 rng(4242);
  for (int t = 0; t < kRandomLines; ++t) {
    const RandomLine r = MakeRandomLine(rng);
    SCOPED_TRACE(Describe(r));
    const std::vector<Pixel> drawn = Drawn(r.line, r.n);
    for (std::size_t i = 1; i < drawn.size(); ++i) {
      const int32_t step = std::abs(drawn[i].first - drawn[i - 1].first) +
                           std::abs(drawn[i].second - drawn[i - 1].second);
      ASSERT_EQ(step, 1) << "pixel " << i << " (" << drawn[i].first << ", " << drawn[i].second
                         << ") after (" << drawn[i - 1].first << ", " << drawn[i - 1].second << ")";
    }
    EXPECT_EQ(std::set<Pixel>(drawn.begin(), drawn.end()).size(), drawn.size());
  }
}

TEST(DenseLine, StaysWithinHalfAPixelOfTheIdealLine) {
  // Pixel i sits at the nearest minor offset of the ideal line (corner pixels are one off).
  std::mt19937_64 rng(99);
  for (int t = 0; t < kRandomLines; ++t) {
    const RandomLine r = MakeRandomLine(rng);
    SCOPED_TRACE(Describe(r));
    const double len = std::hypot(r.dx, r.dy);
    for (int64_t k = 0; k < r.n; ++k) {
      int32_t xs[2], ys[2];
      const int count = r.line.StepPixels(k, xs, ys);
      const double px = xs[count - 1] - r.line.x0, py = ys[count - 1] - r.line.y0;
      // Distance along the minor axis is |cross| / |major component|.
      const double cross = std::abs(px * r.dy - py * r.dx) / len;
      const double major = r.line.dmaj * 1.0;
      ASSERT_LE(cross * len / major, 0.5 + 1e-9) << "step " << k;
    }
  }
}

TEST(DenseLine, CrossingLinesShareAPixel) {
  // Two lines through a random common point at an angle of at least 3 degrees, each running
  // far enough past it that the crossing is a real one: the 4-connected paths must meet.
  std::mt19937_64 rng(31337);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kMinAngle = 3.0 * kPi / 180.0;
  int tested = 0;
  while (tested < kRandomLines) {
    const double px = -100 + 200 * unit(rng), py = -100 + 200 * unit(rng);
    const double a1 = 2 * kPi * unit(rng), a2 = 2 * kPi * unit(rng);
    const double diff = std::abs(std::remainder(a1 - a2, kPi));
    if (diff < kMinAngle) continue;
    // Past the crossing, the other ideal line is at least 6 px away on either side: room for
    // the rounding of origins (0.7 px) and of coarse directions.
    const double overhang = 6.0 / std::sin(diff) + 3.0;
    const auto make = [&](double a, int32_t scale, int64_t& n) {
      const double before = overhang + 40 * unit(rng);
      const auto ox = static_cast<int32_t>(std::lround(px - before * std::cos(a)));
      const auto oy = static_cast<int32_t>(std::lround(py - before * std::sin(a)));
      const auto dx = static_cast<int32_t>(std::lround(scale * std::cos(a)));
      const auto dy = static_cast<int32_t>(std::lround(scale * std::sin(a)));
      const DenseLine line = DenseLine::Make(ox, oy, dx == 0 && dy == 0 ? 1 : dx, dy);
      // Major steps to run past the crossing by `overhang` again.
      const double major = std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
      n = static_cast<int64_t>(std::ceil((before + overhang + 2) * major));
      return line;
    };
    int64_t n1 = 0, n2 = 0;
    // Mix direction resolutions: coarse directions differ from the ideal angle a little.
    const DenseLine l1 = make(a1, 1024, n1);
    const DenseLine l2 = make(a2, tested % 2 == 0 ? 1024 : 64, n2);
    const std::vector<Pixel> p1 = Drawn(l1, n1);
    const std::set<Pixel> s1(p1.begin(), p1.end());
    bool shared = false;
    for (const Pixel& p : Drawn(l2, n2)) shared = shared || s1.count(p) != 0;
    ASSERT_TRUE(shared) << "crossing at (" << px << ", " << py << "), angles " << a1 << " and "
                        << a2;
    // The index relies on this: each line's Occupies() sees some pixel of the other.
    bool seen = false;
    for (const Pixel& p : Drawn(l2, n2)) seen = seen || l1.Occupies(p.first, p.second, n1);
    EXPECT_TRUE(seen);
    ++tested;
  }
}

TEST(DenseLine, NothingIsOccupiedBeforeTheFirstStep) {
  const DenseLine line = DenseLine::Make(0, 0, 5, 3);
  for (int32_t y = -3; y <= 3; ++y) {
    for (int32_t x = -3; x <= 3; ++x) EXPECT_FALSE(line.Occupies(x, y, 0));
  }
  EXPECT_TRUE(line.Occupies(0, 0, 1));
}

}  // namespace
}  // namespace gestalt
