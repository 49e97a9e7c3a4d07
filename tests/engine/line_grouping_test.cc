// Tests of the anytime line grouper (engine/line_grouping.h) on generated images: the corners
// of a rectangle become L-junctions, an edge broken by a small gap becomes a collinearity, a
// line ending just below another becomes a T-junction with a split; and the anytime contract --
// the same seed and cycles give the same junctions, more cycles only add junctions, a run may
// be continued, the observer sees every junction as it is made, budgets stop where they say.
#include "engine/line_grouping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/low_level.h"
#include "tests/support/junction_records.h"
#include "tests/support/line_records.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::DrawFilledRectangle;
using testing::FillPolygon;
using testing::FlatImage;
using testing::JunctionRecords;
using testing::JunctionRecordsOf;
using testing::RandomPolygonScene;
using testing::RecordsOf;
using testing::RectF;
using testing::ViewOfMat;

constexpr double kPi = 3.14159265358979323846;
// Cycles enough for the search lines of the simple shapes below to run out (a textured
// 640 x 480 scene needs about 60000).
constexpr int64_t kManyCycles = 20000;
// A junction "at" a drawn corner: within this distance of the true corner (px).
constexpr double kCornerTolerancePx = 2.0;
// A T-junction's bar pieces end at the split edgel, which is the edgel nearest to the T point.
constexpr double kBarEndTolerancePx = 3.0;

// A frame and its grouper; the grouper reads the frame's segments, so neither moves.
struct Grouping {
  // With the frame's grey image, as the Gestalt tree prepares it (the colour factor).
  explicit Grouping(const cv::Mat& gray, const LineGroupingOptions& options = {}) {
    RunLowLevelSerial(ViewOfMat(gray), LowLevelOptions{}, frame);
    const EdgeMapView image = frame.edge_map();
    grouper.Prepare(frame.lines(), frame.segments(), frame.summary(), options, nullptr, &image);
  }
  Grouping(const Grouping&) = delete;
  Grouping& operator=(const Grouping&) = delete;

  LowLevelFrame frame;
  LineGrouper grouper;
};

LineGroupingOptions Seeded(uint64_t seed) {
  LineGroupingOptions o;
  o.seed = seed;
  return o;
}

struct Point {
  double x, y;
};

Point EndPoint(const LineStore& lines, uint32_t line, int end) {
  const LineId id(line);
  return end == 0 ? Point{lines.x1(id), lines.y1(id)} : Point{lines.x2(id), lines.y2(id)};
}

double Distance(Point a, Point b) { return std::hypot(a.x - b.x, a.y - b.y); }

uint32_t Original(const LineGrouper& g, uint32_t line) { return g.original(LineId(line)).value; }

template <typename Store>
void ExpectColumnsInSync(const Store& store) {
  for (const std::size_t s : store.ColumnSizes()) EXPECT_EQ(s, store.Size());
}

// Checks one junction's shared columns: line ids in range, ends 0 / 1, finite point, gap at
// least 1 px, acc in (0, 1] and sig = max(-ln acc, 1e-6).
template <typename Store>
void ExpectValidJunctions(const LineGrouper& g, const Store& store, const char* what) {
  for (uint32_t i = 0; i < store.Size(); ++i) {
    SCOPED_TRACE(std::string(what) + " " + std::to_string(i));
    const typename Store::IdType id(i);
    for (int k = 0; k < (std::is_same_v<Store, TJunctionStore> ? 3 : 2); ++k) {
      EXPECT_LT(store.line(id, k).value, g.lines().Size());
      EXPECT_TRUE(store.end(id, k) == 0 || store.end(id, k) == 1);
    }
    EXPECT_NE(store.line(id, 0), store.line(id, 1));
    EXPECT_TRUE(std::isfinite(store.x(id)) && std::isfinite(store.y(id)));
    EXPECT_GE(store.gap(id), 1.0f);
    EXPECT_GT(store.acc(id), 0.0f);
    EXPECT_LE(store.acc(id), 1.0f);
    EXPECT_NEAR(store.sig(id), std::max(-std::log(static_cast<double>(store.acc(id))), 1e-6),
                1e-3 * std::max(1.0f, store.sig(id)));
  }
}

// Every invariant of a grouper's output that holds at any budget.
void ExpectValidOutput(const LineGrouper& g, uint32_t original_lines) {
  const LineGroupingSummary& s = g.summary();
  ExpectColumnsInSync(g.collinearities());
  ExpectColumnsInSync(g.l_junctions());
  ExpectColumnsInSync(g.t_junctions());
  ExpectColumnsInSync(g.lines());
  ExpectColumnsInSync(g.search_lines());
  EXPECT_EQ(s.collinearities, g.collinearities().Size());
  EXPECT_EQ(s.l_junctions, g.l_junctions().Size());
  EXPECT_EQ(s.t_junctions, g.t_junctions().Size());
  EXPECT_EQ(s.lines, g.lines().Size());
  EXPECT_EQ(g.lines().Size(), original_lines + s.splits);
  EXPECT_EQ(g.search_lines().Size(), kSearchLinesPerLine * original_lines);
  EXPECT_EQ(s.search_lines, g.search_lines().Size());
  // The growable counter is the number of search lines that can still grow.
  uint32_t growable = 0;
  for (uint32_t i = 0; i < g.search_lines().Size(); ++i) {
    growable += g.search_lines().CanGrow(SearchLineId(i)) ? 1 : 0;
  }
  EXPECT_EQ(s.growable, growable);
  for (uint32_t i = 0; i < g.lines().Size(); ++i) {
    EXPECT_LT(Original(g, i), original_lines);
    if (i < original_lines) {
      EXPECT_EQ(Original(g, i), i);
    }
  }
  ExpectValidJunctions(g, g.collinearities(), "collinearity");
  ExpectValidJunctions(g, g.l_junctions(), "L");
  ExpectValidJunctions(g, g.t_junctions(), "T");
  const TJunctionStore& t = g.t_junctions();
  for (uint32_t i = 0; i < t.Size(); ++i) {
    SCOPED_TRACE("T " + std::to_string(i));
    const TJunctionId id(i);
    const uint32_t pole = t.line(id, 0).value, left = t.line(id, 1).value,
                   right = t.line(id, 2).value;
    // The bars are two pieces of one line, split at the T; the pole is another line.
    EXPECT_NE(left, right);
    EXPECT_EQ(Original(g, left), Original(g, right));
    EXPECT_NE(Original(g, pole), Original(g, left));
    EXPECT_NE(t.end(id, 1), t.end(id, 2));
  }
}

// A T-junction's slots stay at the T: the bars' ends are the pieces' ends at the split point
// (engine/junctions.h), also after later splits of the same line elsewhere, and the pole's
// end is the gap away. (For each slot, some piece of the bar's line does end at the T: the
// message says which, to tell a stale slot from a bad split.)
void ExpectTSlotsAtTheT(const LineGrouper& g) {
  const TJunctionStore& t = g.t_junctions();
  const LineStore& lines = g.lines();
  for (uint32_t i = 0; i < t.Size(); ++i) {
    SCOPED_TRACE("T " + std::to_string(i));
    const TJunctionId id(i);
    const Point at{t.x(id), t.y(id)};
    const Point pole_end = EndPoint(lines, t.line(id, 0).value, t.end(id, 0));
    EXPECT_LE(Distance(pole_end, at), t.gap(id) + kBarEndTolerancePx);
    for (int k = 1; k <= 2; ++k) {
      const uint32_t bar = t.line(id, k).value;
      const int end = t.end(id, k);
      // The piece end of the same original line nearest to the T.
      double best = std::numeric_limits<double>::infinity();
      uint32_t best_line = 0;
      int best_end = 0;
      for (uint32_t q = 0; q < lines.Size(); ++q) {
        if (Original(g, q) != Original(g, bar)) continue;
        for (int e = 0; e < 2; ++e) {
          const double d = Distance(EndPoint(lines, q, e), at);
          if (d < best) {
            best = d;
            best_line = q;
            best_end = e;
          }
        }
      }
      EXPECT_LE(Distance(EndPoint(lines, bar, end), at), kBarEndTolerancePx)
          << (k == 1 ? "left" : "right") << " bar slot (line " << bar << ", end " << end
          << ") is not at the T (" << at.x << ", " << at.y << "); the piece end there is (line "
          << best_line << ", end " << best_end << ") at " << best << " px";
    }
  }
}

// --- perceptual cases ---

// A textured scene with many lines, junctions of every type and splits.
cv::Mat Scene(uint64_t seed) { return RandomPolygonScene(cv::Size(640, 480), 30, seed, 0); }

cv::Mat AxisAlignedRectangle(std::vector<Point>& corners) {
  const RectF r{60, 50, 200, 140};
  corners = {
      {r.x, r.y}, {r.x + r.width, r.y}, {r.x + r.width, r.y + r.height}, {r.x, r.y + r.height}};
  return DrawFilledRectangle(cv::Size(320, 240), r, 60, 200, /*anti_aliased=*/true);
}

cv::Mat RotatedRectangle(std::vector<Point>& corners) {
  const double c = std::cos(20 * kPi / 180), s = std::sin(20 * kPi / 180);
  const Point centre{200.3, 150.6};
  corners.clear();
  std::vector<cv::Point2d> vertices;
  for (const auto& [u, v] : std::vector<Point>{{-100, -70}, {100, -70}, {100, 70}, {-100, 70}}) {
    corners.push_back({centre.x + c * u - s * v, centre.y + s * u + c * v});
    vertices.emplace_back(corners.back().x, corners.back().y);
  }
  cv::Mat image = FlatImage(cv::Size(400, 300), 200);
  FillPolygon(image, vertices, 60);
  return image;
}

void ExpectLJunctionAtEveryCorner(const cv::Mat& image, const std::vector<Point>& corners) {
  Grouping g(image);
  ASSERT_GE(g.frame.lines().Size(), 4u);
  const LineGroupingSummary& s = g.grouper.Run(Budget::Cycles(kManyCycles));
  ExpectValidOutput(g.grouper, g.frame.lines().Size());
  const LJunctionStore& l = g.grouper.l_junctions();
  for (const Point& corner : corners) {
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t i = 0; i < l.Size(); ++i) {
      const LJunctionId id(i);
      best = std::min(best, Distance({l.x(id), l.y(id)}, corner));
    }
    EXPECT_LE(best, kCornerTolerancePx)
        << "no L-junction at corner (" << corner.x << ", " << corner.y << "); " << l.Size()
        << " L-junctions after " << s.cycles << " cycles";
  }
}

TEST(LineGrouper, AxisAlignedRectangleGivesAnLJunctionAtEachCorner) {
  std::vector<Point> corners;
  const cv::Mat image = AxisAlignedRectangle(corners);
  ExpectLJunctionAtEveryCorner(image, corners);
}

// The colour factor (reference 4.4 f_col, on grey levels) reads the arms' inner sides: the
// corner of a grey-120 square whose outer sides are a grey-200 and a grey-40 region (the
// background is split along the diagonal through the corner). Inner sides alike give the
// factor's floor; the outer sides would give 1.
TEST(LineGrouper, ColourFactorReadsTheInnerSidesOfAnLJunction) {
  cv::Mat image = FlatImage(cv::Size(320, 320), 40);
  FillPolygon(image, {{0, 0}, {320, 0}, {320, 320}}, 200);  // above the diagonal y = x
  FillPolygon(image, {{100, 100}, {260, 100}, {260, 260}, {100, 260}}, 120);
  LineGroupingOptions off;
  off.grey_factor = false;
  Grouping g_on(image), g_off(image, off);
  g_on.grouper.Run(Budget::Cycles(kManyCycles));
  g_off.grouper.Run(Budget::Cycles(kManyCycles));
  // Growth does not read acc: the same junctions, in the same order.
  const LJunctionStore& on = g_on.grouper.l_junctions();
  const LJunctionStore& o = g_off.grouper.l_junctions();
  ASSERT_EQ(on.Size(), o.Size());
  int corners = 0;
  for (uint32_t k = 0; k < on.Size(); ++k) {
    const LJunctionId id(k);
    ASSERT_EQ(on.x(id), o.x(id));
    EXPECT_LE(on.acc(id), o.acc(id));
    if (std::hypot(on.x(id) - 100, on.y(id) - 100) > kCornerTolerancePx) continue;
    // Both arms of the square's corner (one horizontal, one vertical).
    const LineStore& lines = g_on.grouper.lines();
    const auto axis_aligned = [&](int arm) {
      const LineId l = on.line(id, arm);
      return std::abs(lines.x2(l) - lines.x1(l)) < 1 || std::abs(lines.y2(l) - lines.y1(l)) < 1;
    };
    if (!axis_aligned(0) || !axis_aligned(1)) continue;
    ++corners;
    // acc = 1 - exp(-x f_col): the exponents' ratio is f_col.
    const double x_on = -std::log1p(-static_cast<double>(on.acc(id)));
    const double x_off = -std::log1p(-static_cast<double>(o.acc(id)));
    EXPECT_NEAR(x_on / x_off, LineGroupingOptions{}.min_grey_factor, 0.01);
  }
  EXPECT_GE(corners, 1);
}

TEST(LineGrouper, RotatedRectangleGivesAnLJunctionAtEachCorner) {
  std::vector<Point> corners;
  const cv::Mat image = RotatedRectangle(corners);
  ExpectLJunctionAtEveryCorner(image, corners);
}

// A dark bar along row 90..102 broken by a 6 px gap at x = 190..196.
constexpr double kBarTop = 90, kBarBottom = 102, kGapStart = 190, kGapEnd = 196;

cv::Mat BrokenBar() {
  cv::Mat image = DrawFilledRectangle(cv::Size(400, 200), {40, kBarTop, kGapStart - 40, 12}, 200,
                                      40, /*anti_aliased=*/true);
  const cv::Mat right = DrawFilledRectangle(
      cv::Size(400, 200), {kGapEnd, kBarTop, 320 - kGapEnd, 12}, 200, 40, /*anti_aliased=*/true);
  cv::min(image, right, image);
  return image;
}

TEST(LineGrouper, EdgeBrokenByASmallGapGivesACollinearity) {
  Grouping g(BrokenBar());
  g.grouper.Run(Budget::Cycles(kManyCycles));
  ExpectValidOutput(g.grouper, g.frame.lines().Size());
  const LineStore& lines = g.grouper.lines();
  // Horizontal within 1 px of row `y`, entirely left or right of the gap.
  const auto on_side = [&](LineId id, double y, bool left) {
    const double x_max = std::max(lines.x1(id), lines.x2(id));
    const double x_min = std::min(lines.x1(id), lines.x2(id));
    return std::abs(lines.y1(id) - y) <= 1.0 && std::abs(lines.y2(id) - y) <= 1.0 &&
           (left ? x_max <= kGapStart + 1 : x_min >= kGapEnd - 1) && x_max - x_min > 50;
  };
  const CollinearityStore& c = g.grouper.collinearities();
  for (const double y : {kBarTop, kBarBottom}) {
    bool joined = false;
    for (uint32_t i = 0; i < c.Size(); ++i) {
      const CollinearityId id(i);
      const LineId a = c.line(id, 0), b = c.line(id, 1);
      if ((on_side(a, y, true) && on_side(b, y, false)) ||
          (on_side(a, y, false) && on_side(b, y, true))) {
        joined = true;
        EXPECT_NEAR(c.gap(id), kGapEnd - kGapStart, 3.0);
        EXPECT_NEAR(c.x(id), (kGapStart + kGapEnd) / 2, 2.0);
        EXPECT_NEAR(c.y(id), y, 1.0);
      }
    }
    EXPECT_TRUE(joined) << "the two edges along row " << y << " are not joined; " << c.Size()
                        << " collinearities";
  }
}

// A long dark band (its lower edge along row 100) and a dark post below it whose top is 5 px
// under the band: the post's sides end just short of the band's edge.
cv::Mat PostUnderBand() {
  cv::Mat image = DrawFilledRectangle(cv::Size(400, 300), {20, 40, 360, 60}, 200, 50, true);
  const cv::Mat post = DrawFilledRectangle(cv::Size(400, 300), {180, 105, 35, 155}, 200, 50, true);
  cv::min(image, post, image);
  return image;
}

TEST(LineGrouper, LineEndingBelowAnotherGivesATJunctionAndASplit) {
  Grouping g(PostUnderBand());
  const uint32_t before = g.frame.lines().Size();
  const LineGroupingSummary& s = g.grouper.Run(Budget::Cycles(kManyCycles));
  ExpectValidOutput(g.grouper, before);
  EXPECT_GT(s.t_junctions, 0u);
  EXPECT_GT(s.splits, 0u);
  EXPECT_GT(g.grouper.lines().Size(), before);
  // A T at the foot of each side of the post, on the band's edge (row 100).
  const TJunctionStore& t = g.grouper.t_junctions();
  for (const double x : {180.0, 215.0}) {
    bool found = false;
    for (uint32_t i = 0; i < t.Size(); ++i) {
      const TJunctionId id(i);
      if (std::abs(t.x(id) - x) > 2.0 || std::abs(t.y(id) - 100.0) > 2.0) continue;
      found = true;
      // The pole is the post's vertical side, the bars pieces of the band's horizontal edge.
      const LineId pole = t.line(id, 0), bar = t.line(id, 1);
      const LineStore& lines = g.grouper.lines();
      EXPECT_NEAR(lines.x1(pole), x, 2.0);
      EXPECT_NEAR(lines.x2(pole), x, 2.0);
      EXPECT_NEAR(lines.y1(bar), 100.0, 1.0);
      EXPECT_NEAR(lines.y2(bar), 100.0, 1.0);
    }
    EXPECT_TRUE(found) << "no T-junction at (" << x << ", 100); " << t.Size() << " in all";
  }
}

// A dark block whose top-left corner is notched: its left side runs up 4 px past the row of
// its top edge, whose line starts 6 px to the right (the notch's own edges are too short for
// lines). The top line's tangent meets the left side 4 px below its end.
cv::Mat NotchedBlock() {
  cv::Mat image = DrawFilledRectangle(cv::Size(400, 300), {100, 100, 200, 100}, 200, 50, true);
  const cv::Mat notch = DrawFilledRectangle(cv::Size(400, 300), {106, 90, 214, 14}, 0, 255, true);
  cv::max(image, notch, image);
  return image;
}

// Such a corner is too close to the side's end for a T (the bar beyond it would be under
// min_bar_px), so it is an L at the side's end (reference 4.1 step 4), although the corner
// lies behind that end by more than max_behind_px: the side may run on past it by up to
// min_bar_px.
TEST(LineGrouper, ALineThatOvershootsACornerByLessThanABarGivesAnLJunction) {
  LineGroupingOptions o;
  o.min_bar_px = 6;
  Grouping g(NotchedBlock(), o);
  g.grouper.Run(Budget::Cycles(kManyCycles));
  ExpectValidOutput(g.grouper, g.frame.lines().Size());
  EXPECT_EQ(g.grouper.t_junctions().Size(), 0u);
  const LJunctionStore& l = g.grouper.l_junctions();
  double best = std::numeric_limits<double>::infinity();
  for (uint32_t i = 0; i < l.Size(); ++i) {
    best = std::min(best, Distance({l.x(LJunctionId(i)), l.y(LJunctionId(i))}, {100, 104}));
  }
  EXPECT_LE(best, kCornerTolerancePx) << l.Size() << " L-junctions";
}

// Three posts under one band: the band's line is split three times, so some split falls on
// a piece that already ends at an earlier T.
cv::Mat PostsUnderBand() {
  cv::Mat image = DrawFilledRectangle(cv::Size(480, 300), {20, 40, 440, 60}, 200, 50, true);
  for (const double x : {90.0, 220.0, 350.0}) {
    const cv::Mat post = DrawFilledRectangle(cv::Size(480, 300), {x, 105, 40, 155}, 200, 50, true);
    cv::min(image, post, image);
  }
  return image;
}

TEST(LineGrouper, TJunctionSlotsStayAtTheTAfterLaterSplits) {
  {
    SCOPED_TRACE("posts under a band");
    Grouping g(PostsUnderBand());
    g.grouper.Run(Budget::Cycles(kManyCycles));
    EXPECT_GE(g.grouper.summary().splits, 2u);
    ExpectTSlotsAtTheT(g.grouper);
  }
  for (const uint64_t scene : {5u, 7u, 8u}) {
    SCOPED_TRACE("scene " + std::to_string(scene));
    Grouping g(Scene(scene));
    g.grouper.Run(Budget::Cycles(kManyCycles));
    EXPECT_GT(g.grouper.summary().splits, 0u);
    ExpectTSlotsAtTheT(g.grouper);
  }
}

TEST(LineGrouper, FlatImageGivesNothingToGrow) {
  Grouping g(FlatImage(cv::Size(160, 120), 90));
  const LineGroupingSummary& s = g.grouper.Run(Budget::Cycles(100));
  EXPECT_EQ(s.stop, StopReason::kExhausted);
  EXPECT_EQ(s.cycles, 0);
  EXPECT_EQ(s.growable, 0u);
  EXPECT_EQ(s.collinearities + s.l_junctions + s.t_junctions, 0u);
  ExpectValidOutput(g.grouper, 0);
}

// --- the anytime contract ---

TEST(LineGrouper, SameSeedAndCyclesGiveIdenticalOutput) {
  const cv::Mat image = Scene(5);
  Grouping a(image), b(image);
  a.grouper.Run(Budget::Cycles(kManyCycles));
  b.grouper.Run(Budget::Cycles(kManyCycles));
  const JunctionRecords ja = JunctionRecordsOf(a.grouper), jb = JunctionRecordsOf(b.grouper);
  EXPECT_GT(ja.collinearities.size(), 0u);
  EXPECT_GT(ja.l_junctions.size(), 0u);
  EXPECT_GT(ja.t_junctions.size(), 0u);
  EXPECT_EQ(ja.collinearities, jb.collinearities);
  EXPECT_EQ(ja.l_junctions, jb.l_junctions);
  EXPECT_EQ(ja.t_junctions, jb.t_junctions);
  EXPECT_EQ(RecordsOf(a.grouper.lines()), RecordsOf(b.grouper.lines()));
  EXPECT_EQ(a.grouper.summary().steps, b.grouper.summary().steps);
  EXPECT_EQ(a.grouper.summary().intersections, b.grouper.summary().intersections);
}

TEST(LineGrouper, PrepareAgainStartsOver) {
  const cv::Mat image = Scene(5);
  Grouping a(image);
  a.grouper.Run(Budget::Cycles(3000));
  const JunctionRecords first = JunctionRecordsOf(a.grouper);
  const auto first_lines = RecordsOf(a.grouper.lines());
  const EdgeMapView grey = a.frame.edge_map();
  a.grouper.Prepare(a.frame.lines(), a.frame.segments(), a.frame.summary(), {}, nullptr, &grey);
  EXPECT_EQ(a.grouper.summary().cycles, 0);
  EXPECT_EQ(a.grouper.l_junctions().Size(), 0u);
  a.grouper.Run(Budget::Cycles(3000));
  EXPECT_EQ(JunctionRecordsOf(a.grouper), first);
  EXPECT_EQ(RecordsOf(a.grouper.lines()), first_lines);
}

TEST(LineGrouper, OtherSeedsGiveOtherButValidOutput) {
  const cv::Mat image = Scene(5);
  Grouping reference(image, Seeded(1));
  reference.grouper.Run(Budget::Cycles(5000));
  const JunctionRecords ref = JunctionRecordsOf(reference.grouper);
  int differing = 0;
  for (const uint64_t seed : {2u, 3u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Grouping g(image, Seeded(seed));
    g.grouper.Run(Budget::Cycles(5000));
    ExpectValidOutput(g.grouper, g.frame.lines().Size());
    EXPECT_GT(g.grouper.l_junctions().Size(), 0u);
    if (!(JunctionRecordsOf(g.grouper) == ref)) ++differing;
  }
  EXPECT_GT(differing, 0) << "the seed has no effect on the growth order";
}

// `later` keeps every junction of `earlier` at the same id with the same values. Only line
// slots may differ: a later split moves a junction at a line's END to the new piece, a line
// created after `earlier` (earlier_lines and up) of the same original line.
template <int kLines>
void ExpectPrefix(const std::vector<testing::JunctionRecord<kLines>>& earlier,
                  const std::vector<testing::JunctionRecord<kLines>>& later, uint32_t earlier_lines,
                  const LineGrouper& g, const char* what) {
  ASSERT_LE(earlier.size(), later.size()) << what << ": junctions were removed";
  for (std::size_t i = 0; i < earlier.size(); ++i) {
    EXPECT_TRUE(testing::SameExceptLines(earlier[i], later[i]))
        << what << " " << i << ": " << earlier[i] << " became " << later[i];
    for (int k = 0; k < kLines; ++k) {
      const uint32_t a = earlier[i].line[k], b = later[i].line[k];
      if (a == b) continue;
      EXPECT_GE(b, earlier_lines) << what << " " << i << " slot " << k;
      EXPECT_EQ(Original(g, a), Original(g, b)) << what << " " << i << " slot " << k;
    }
  }
}

struct Snapshot {
  JunctionRecords junctions;
  uint32_t lines = 0;
  int64_t cycles = 0;
};

Snapshot Take(const LineGrouper& g) {
  return {JunctionRecordsOf(g), g.lines().Size(), g.summary().cycles};
}

void ExpectPrefix(const Snapshot& earlier, const Snapshot& later, const LineGrouper& g) {
  ExpectPrefix(earlier.junctions.collinearities, later.junctions.collinearities, earlier.lines, g,
               "collinearity");
  ExpectPrefix(earlier.junctions.l_junctions, later.junctions.l_junctions, earlier.lines, g, "L");
  ExpectPrefix(earlier.junctions.t_junctions, later.junctions.t_junctions, earlier.lines, g, "T");
  EXPECT_LE(earlier.lines, later.lines);
}

TEST(LineGrouper, ContinuingARunEqualsOneLongerRun) {
  const cv::Mat image = Scene(7);
  constexpr int64_t kFirst = 2500, kSecond = 4000;
  Grouping once(image), twice(image);
  once.grouper.Run(Budget::Cycles(kFirst + kSecond));
  twice.grouper.Run(Budget::Cycles(kFirst));
  const Snapshot middle = Take(twice.grouper);
  EXPECT_EQ(middle.cycles, kFirst);
  const LineGroupingSummary& s = twice.grouper.Run(Budget::Cycles(kSecond));
  EXPECT_EQ(s.cycles, kFirst + kSecond);
  EXPECT_EQ(s.stop, StopReason::kCycles);
  // The continued run kept every junction of the first part ...
  ExpectPrefix(middle, Take(twice.grouper), twice.grouper);
  // ... and is the same as one run of the summed budget.
  EXPECT_EQ(JunctionRecordsOf(twice.grouper), JunctionRecordsOf(once.grouper));
  EXPECT_EQ(RecordsOf(twice.grouper.lines()), RecordsOf(once.grouper.lines()));
  ExpectValidOutput(twice.grouper, twice.frame.lines().Size());
}

TEST(LineGrouper, MoreCyclesNeverRemoveAJunction) {
  for (const uint64_t scene : {7u, 8u}) {
    SCOPED_TRACE("scene " + std::to_string(scene));
    const cv::Mat image = Scene(scene);
    // Fresh runs of growing budgets, and one run continued through the same budgets.
    Grouping continued(image);
    Snapshot previous_fresh, previous_continued;
    bool first = true;
    for (const int64_t cycles : {0, 50, 400, 1500, 4000, 9000, 16000, 40000, 100000}) {
      SCOPED_TRACE("cycles " + std::to_string(cycles));
      Grouping fresh(image);
      fresh.grouper.Run(Budget::Cycles(cycles));
      ExpectValidOutput(fresh.grouper, fresh.frame.lines().Size());
      continued.grouper.Run(Budget::Cycles(cycles - continued.grouper.summary().cycles));
      // Until everything has grown, a budget of cycles is spent exactly.
      const LineGroupingSummary& f = fresh.grouper.summary();
      if (f.stop == StopReason::kCycles) {
        EXPECT_EQ(f.cycles, cycles);
      }
      EXPECT_TRUE(f.stop == StopReason::kCycles ||
                  (f.stop == StopReason::kExhausted && f.cycles <= cycles));
      EXPECT_EQ(continued.grouper.summary().cycles, f.cycles);
      EXPECT_EQ(continued.grouper.summary().stop, f.stop);
      const Snapshot now_fresh = Take(fresh.grouper), now_continued = Take(continued.grouper);
      EXPECT_EQ(now_fresh.junctions, now_continued.junctions);
      if (!first) {
        ExpectPrefix(previous_fresh, now_fresh, fresh.grouper);
        ExpectPrefix(previous_continued, now_continued, continued.grouper);
      }
      first = false;
      previous_fresh = now_fresh;
      previous_continued = now_continued;
    }
    EXPECT_GT(previous_fresh.junctions.t_junctions.size(), 0u) << "no splits were exercised";
    EXPECT_EQ(continued.grouper.summary().stop, StopReason::kExhausted) << "budgets too small";
  }
}

TEST(LineGrouper, ObserverSeesEveryJunctionAsItIsCreated) {
  for (const uint64_t scene : {5u, 9u}) {
    SCOPED_TRACE("scene " + std::to_string(scene));
    Grouping g(Scene(scene));
    std::vector<JunctionEvent> events;
    const LineGrouper& grouper = g.grouper;
    const JunctionObserver observer = [&](const JunctionEvent& e) {
      // The junction reported is the newest of its store, complete with its columns.
      switch (e.type) {
        case JunctionType::kCollinearity:
          EXPECT_EQ(e.id + 1, grouper.collinearities().Size());
          break;
        case JunctionType::kL:
          EXPECT_EQ(e.id + 1, grouper.l_junctions().Size());
          break;
        case JunctionType::kT:
          EXPECT_EQ(e.id + 1, grouper.t_junctions().Size());
          break;
        case JunctionType::kE:
          EXPECT_EQ(e.id + 1, grouper.e_junctions().Size());
          break;
        case JunctionType::kApex:
          EXPECT_EQ(e.id + 1, grouper.apexes().Size());
          break;
      }
      events.push_back(e);
    };
    // Two calls: the observer of each sees only its own call's junctions.
    g.grouper.Run(Budget::Cycles(3000), observer);
    const std::size_t first_call = events.size();
    g.grouper.Run(Budget::Cycles(9000), observer);
    EXPECT_GT(events.size(), first_call);
    const uint32_t observed_sizes[3] = {g.grouper.collinearities().Size(),
                                        g.grouper.l_junctions().Size(),
                                        g.grouper.t_junctions().Size()};
    g.grouper.Run(Budget::Cycles(1000));  // no observer: not reported anywhere
    const std::size_t unobserved_from = events.size();

    // Per type, ids come in creation order without gaps, except the junction that joins the
    // two pieces of a split line: CreateT makes it with inform = false. Those are exactly the
    // junctions between two pieces of one original line.
    const auto check = [&](JunctionType type, const auto& store, const char* what) {
      std::vector<uint32_t> reported;
      for (std::size_t i = 0; i < unobserved_from; ++i) {
        if (events[i].type == type) reported.push_back(events[i].id);
      }
      std::vector<uint32_t> expected;
      uint32_t hidden = 0;
      for (uint32_t i = 0; i < observed_sizes[static_cast<int>(type)]; ++i) {
        const typename std::decay_t<decltype(store)>::IdType id(i);
        const bool split_join = Original(g.grouper, store.line(id, 0).value) ==
                                Original(g.grouper, store.line(id, 1).value);
        if (split_join) {
          ++hidden;
        } else {
          expected.push_back(i);
        }
      }
      EXPECT_EQ(reported, expected) << what;
      return hidden;
    };
    const uint32_t hidden =
        check(JunctionType::kCollinearity, g.grouper.collinearities(), "collinearities") +
        check(JunctionType::kL, g.grouper.l_junctions(), "L-junctions");
    check(JunctionType::kT, g.grouper.t_junctions(), "T-junctions");
    // At most one unreported junction per split.
    EXPECT_LE(hidden, g.grouper.summary().splits);
    EXPECT_GT(g.grouper.summary().splits, 0u);
    ExpectValidOutput(g.grouper, g.frame.lines().Size());
  }
}

TEST(LineGrouper, ObserverCountMatchesTheStores) {
  Grouping g(Scene(6));
  uint32_t seen[3] = {0, 0, 0};
  const LineGroupingSummary& s =
      g.grouper.Run(Budget::Cycles(kManyCycles),
                    [&](const JunctionEvent& e) { ++seen[static_cast<int>(e.type)]; });
  // Everything is reported except one junction between the pieces of each split (when the
  // pieces could be joined at all).
  EXPECT_EQ(seen[2], s.t_junctions);
  const uint32_t unreported = s.collinearities + s.l_junctions - seen[0] - seen[1];
  EXPECT_LE(unreported, s.splits);
  EXPECT_GE(unreported + s.t_junctions, s.splits) << "fewer T-junctions than splits";
}

// --- budgets ---

TEST(LineGrouper, CycleBudgetStopsAtExactlyThatManyCycles) {
  Grouping g(Scene(5));
  for (const int64_t n : {0, 1, 63, 64, 65, 1000}) {
    const int64_t before = g.grouper.summary().cycles;
    const LineGroupingSummary& s = g.grouper.Run(Budget::Cycles(n));
    EXPECT_EQ(s.stop, StopReason::kCycles) << n;
    EXPECT_EQ(s.cycles - before, n);
    EXPECT_GT(s.growable, 0u);
  }
  ExpectValidOutput(g.grouper, g.frame.lines().Size());
}

TEST(LineGrouper, ZeroMillisecondsRunsNoCycle) {
  Grouping g(Scene(5));
  const LineGroupingSummary& s = g.grouper.Run(Budget::Milliseconds(0));
  EXPECT_EQ(s.stop, StopReason::kTime);
  EXPECT_EQ(s.cycles, 0);
  EXPECT_EQ(s.steps, 0);
  EXPECT_EQ(s.collinearities + s.l_junctions + s.t_junctions, 0u);
  // Both limits: whichever ends first.
  Budget both = Budget::Cycles(10);
  both.ms = 0;
  EXPECT_EQ(g.grouper.Run(both).cycles, 0);
  both.ms = 1e9;
  EXPECT_EQ(g.grouper.Run(both).stop, StopReason::kCycles);
  EXPECT_EQ(g.grouper.summary().cycles, 10);
}

TEST(LineGrouper, TimeBudgetStopsWithTime) {
  Grouping g(Scene(5));
  const LineGroupingSummary& s = g.grouper.Run(Budget::Milliseconds(1));
  // Either the clock ran out, or (on a very fast machine) everything grew.
  EXPECT_TRUE(s.stop == StopReason::kTime || s.stop == StopReason::kExhausted);
  if (s.stop == StopReason::kTime) {
    EXPECT_GE(s.elapsed_ms, 1.0);
  }
  ExpectValidOutput(g.grouper, g.frame.lines().Size());
}

TEST(LineGrouper, UnlimitedRunEndsExhaustedWithNothingGrowable) {
  std::vector<Point> corners;
  for (const cv::Mat& image : {AxisAlignedRectangle(corners), PostUnderBand(), BrokenBar(),
                               RandomPolygonScene(cv::Size(240, 180), 12, 3, 0), Scene(8)}) {
    Grouping g(image);
    const LineGroupingSummary& s = g.grouper.Run(Budget{});
    EXPECT_EQ(s.stop, StopReason::kExhausted);
    EXPECT_EQ(s.growable, 0u);
    EXPECT_GT(s.cycles, 0);
    ExpectValidOutput(g.grouper, g.frame.lines().Size());
    // Nothing is left: a further run does nothing.
    const JunctionRecords done = JunctionRecordsOf(g.grouper);
    const int64_t cycles = s.cycles;
    EXPECT_EQ(g.grouper.Run(Budget::Cycles(100)).stop, StopReason::kExhausted);
    EXPECT_EQ(g.grouper.summary().cycles, cycles);
    EXPECT_EQ(JunctionRecordsOf(g.grouper), done);
  }
}

TEST(LineGroupingOptions, ValidateRejectsBadValues) {
  EXPECT_TRUE(LineGroupingOptions{}.Validate().ok());
  const auto bad = [](auto set) {
    LineGroupingOptions o;
    set(o);
    return o.Validate().code() == StatusCode::kInvalidArgument;
  };
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.collinear_angle = 0; }));
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.collinear_angle = 2; }));
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.collinear_angle = NAN; }));
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.min_bar_px = -1; }));
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.max_behind_px = NAN; }));
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.normal_length_factor = 0; }));
  EXPECT_TRUE(bad([](LineGroupingOptions& o) { o.max_hops = -1; }));
}

}  // namespace
}  // namespace gestalt
