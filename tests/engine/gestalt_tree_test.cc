// Tests of the cube branch of the Gestalt tree (engine/gestalt_tree.h) on drawn images: a drawn
// cube becomes a cube hypothesis with its vertices where they were drawn, one face a rectangle
// and no cube, two faces a flap, flat and noisy images no cube; masking keeps the stronger of
// two overlapping hypotheses; and the anytime contract above the junctions -- same seed and
// cycles give the same Gestalts, more cycles never lose a cube.
#include "engine/gestalt_tree.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "engine/low_level.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::AddGaussianNoise;
using testing::FillPolygon;
using testing::FlatImage;
using testing::ViewOfMat;

// Cycles enough for the search lines of a few drawn shapes to run out.
constexpr int64_t kManyCycles = 40000;
// Issue 4: a drawn cube's hypothesis has its vertices within 2 px of the drawn ones.
constexpr double kVertexTolerancePx = 2.0;

struct Tree {
  explicit Tree(const cv::Mat& gray, uint64_t seed = 1) {
    RunLowLevelSerial(ViewOfMat(gray), LowLevelOptions{}, frame);
    GestaltOptions o;
    o.lines.seed = seed;
    tree.Prepare(frame.lines(), frame.segments(), frame.summary(), o);
  }
  // With these options and the frame's edge map (for the tests of edge evidence: edge steps,
  // folds that run on).
  Tree(const cv::Mat& gray, const GestaltOptions& o) {
    RunLowLevelSerial(ViewOfMat(gray), LowLevelOptions{}, frame);
    tree.Prepare(frame.lines(), frame.segments(), frame.summary(), o, nullptr, frame.edge_map());
  }
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  LowLevelFrame frame;
  GestaltTree tree;
};

// A cube drawn as three flat-shaded faces meeting at `c`, with edges c -> c + e[k].
struct DrawnCube {
  Vec2 c;
  std::array<Vec2, 3> e;
  // The 6 silhouette vertices.
  std::vector<Vec2> Silhouette() const {
    return {c + e[0], c + e[0] + e[1], c + e[1], c + e[1] + e[2], c + e[2], c + e[2] + e[0]};
  }
};

cv::Point2d P(Vec2 v) { return {v.x, v.y}; }

void DrawFace(cv::Mat& img, Vec2 c, Vec2 a, Vec2 b, uint8_t grey) {
  FillPolygon(img, {P(c), P(c + a), P(c + a + b), P(c + b)}, grey);
}

void DrawCube(cv::Mat& img, const DrawnCube& k, const std::array<uint8_t, 3>& greys) {
  DrawFace(img, k.c, k.e[0], k.e[1], greys[0]);
  DrawFace(img, k.c, k.e[1], k.e[2], greys[1]);
  DrawFace(img, k.c, k.e[2], k.e[0], greys[2]);
}

// The standard test cube: a vertical edge down from c, two receding edges up-left and up-right.
DrawnCube StandardCube(Vec2 c, double scale = 1.0) {
  return {c, {Vec2{2, 92} * scale, Vec2{-104, -28} * scale, Vec2{96, -36} * scale}};
}

// A drawn cube in CubeGeometry's vertex layout (engine/cubes.h), hidden vertex not yet set.
CubeGeometry Layout(const DrawnCube& k) {
  CubeGeometry g;
  g.v = {k.c,
         k.c + k.e[0],
         k.c + k.e[1],
         k.c + k.e[2],
         k.c + k.e[0] + k.e[1],
         k.c + k.e[1] + k.e[2],
         k.c + k.e[2] + k.e[0],
         Vec2{}};
  return g;
}

double NearestDistance(const std::vector<Vec2>& pts, Vec2 p) {
  double best = 1e300;
  for (const Vec2& q : pts) best = std::min(best, Distance(p, q));
  return best;
}

// Unmasked cubes (the output) whose outline has a vertex within tolerance of every drawn
// silhouette vertex and no vertex far from them.
int MatchingCubes(const GestaltTree& t, const DrawnCube& k, bool need_three_faces) {
  int n = 0;
  const std::vector<Vec2> truth = k.Silhouette();
  for (uint32_t i = 0; i < t.cubes().Size(); ++i) {
    const CubeId id(i);
    if (t.cubes().masked(id)) continue;
    if (need_three_faces && Evidence(t.cubes().kind(id)) == 0) continue;
    const std::vector<Vec2> outline = t.cubes().Outline(id);
    bool ok = outline.size() == truth.size();
    for (const Vec2& v : truth) ok = ok && NearestDistance(outline, v) <= kVertexTolerancePx;
    if (need_three_faces) {
      ok = ok && Distance(t.cubes().geometry(id).v[0], k.c) <= kVertexTolerancePx;
    }
    n += ok ? 1 : 0;
  }
  return n;
}

int UnmaskedCubes(const GestaltTree& t) {
  int n = 0;
  for (uint32_t i = 0; i < t.cubes().Size(); ++i) n += t.cubes().masked(CubeId(i)) ? 0 : 1;
  return n;
}

// The whole tree on `img` for kManyCycles: its unmasked two-face cubes.
int UnmaskedTwoFaceCubes(const cv::Mat& img, const GestaltOptions& o) {
  Tree t(img, o);
  t.tree.Run(Budget::Cycles(kManyCycles));
  const CubeStore& cubes = t.tree.cubes();
  int n = 0;
  for (uint32_t i = 0; i < cubes.Size(); ++i) {
    const CubeId id(i);
    n += !cubes.masked(id) && cubes.kind(id) == CubeKind::kTwoFaces ? 1 : 0;
  }
  return n;
}

template <typename Store>
void ExpectColumnsInSync(const Store& store) {
  for (const std::size_t s : store.ColumnSizes()) EXPECT_EQ(s, store.Size());
}

TEST(GestaltTree, DrawnCubeGivesACubeWithItsVertices) {
  cv::Mat img = FlatImage({640, 480}, 40);
  const DrawnCube k = StandardCube({330, 250});
  DrawCube(img, k, {140, 210, 90});
  Tree t(img);
  t.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GE(t.tree.rectangles().Size(), 3u);
  EXPECT_GE(t.tree.flaps().Size(), 2u);
  EXPECT_EQ(MatchingCubes(t.tree, k, /*need_three_faces=*/true), 1);
  // The estimated hidden vertex lies inside the silhouette, near c + sum of edges.
  for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
    const CubeId id(i);
    if (t.tree.cubes().masked(id) || Evidence(t.tree.cubes().kind(id)) == 0) continue;
    const Vec2 hidden = t.tree.cubes().geometry(id).v[7];
    EXPECT_LT(Distance(hidden, k.c + k.e[0] + k.e[1] + k.e[2]), 20.0);
  }
  ExpectColumnsInSync(t.tree.closures());
  ExpectColumnsInSync(t.tree.rectangles());
  ExpectColumnsInSync(t.tree.flaps());
  ExpectColumnsInSync(t.tree.cubes());
}

TEST(GestaltTree, OneFaceGivesARectangleButNoCube) {
  cv::Mat img = FlatImage({640, 480}, 40);
  DrawFace(img, {220, 150}, {190, 12}, {-8, 160}, 170);
  Tree t(img);
  t.tree.Run(Budget::Cycles(kManyCycles));
  ASSERT_GE(t.tree.rectangles().Size(), 1u);
  // The strongest rectangle is the drawn face.
  uint32_t best = 0;
  for (uint32_t i = 1; i < t.tree.rectangles().Size(); ++i) {
    if (t.tree.rectangles().sig(RectangleId(i)) > t.tree.rectangles().sig(RectangleId(best))) {
      best = i;
    }
  }
  const std::vector<Vec2> truth = {{220, 150}, {410, 162}, {402, 322}, {212, 310}};
  for (int q = 0; q < 4; ++q) {
    const Vec2 corner = t.tree.rectangles().corner(RectangleId(best), q);
    EXPECT_LE(NearestDistance(truth, corner), kVertexTolerancePx);
  }
  EXPECT_FALSE(t.tree.rectangles().masked(RectangleId(best)));
  EXPECT_EQ(t.tree.flaps().Size(), 0u);
  EXPECT_EQ(UnmaskedCubes(t.tree), 0);
}

TEST(GestaltTree, TwoFacesGiveAFlapAndNoThreeFaceCube) {
  cv::Mat img = FlatImage({640, 480}, 40);
  const Vec2 c{320, 160};
  DrawFace(img, c, {0, 150}, {-120, -20}, 150);
  DrawFace(img, c, {0, 150}, {110, -25}, 90);
  Tree t(img);
  t.tree.Run(Budget::Cycles(kManyCycles));
  ASSERT_GE(t.tree.flaps().Size(), 1u);
  bool shared_edge_found = false;
  for (uint32_t i = 0; i < t.tree.flaps().Size(); ++i) {
    const FlapGeometry& f = t.tree.flaps().geometry(FlapId(i));
    const std::vector<Vec2> ends = {c, c + Vec2{0, 150}};
    shared_edge_found |= NearestDistance(ends, f.inner[0]) <= kVertexTolerancePx &&
                         NearestDistance(ends, f.inner[1]) <= kVertexTolerancePx;
  }
  EXPECT_TRUE(shared_edge_found);
  for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
    const CubeId id(i);
    if (!t.tree.cubes().masked(id)) {
      EXPECT_EQ(Evidence(t.tree.cubes().kind(id)), 0);  // two faces, or a face and a strip
    }
  }
}

// Way 6 (CubeOptions::cut_faces): a box behind another shows its left and top faces whole and
// a strip of its right face; the box in front hides the rest, its top edge along the hidden
// box's fold. The strip closes the flap of the two whole faces into a cube whose outline is
// the whole box's; without the rule, only two-face cubes stand there.
TEST(GestaltTree, ABoxBehindAnotherIsClosedByTheStripOfItsThirdFace) {
  cv::Mat img = FlatImage({640, 480}, 40);
  const DrawnCube behind = StandardCube({250, 230});
  DrawCube(img, behind, {140, 210, 90});
  // The occluder: a face whose top edge runs 1 px under the fold c -> c + e2, from 0.3 of it on.
  const Vec2 down{0, 1};
  const Vec2 q0 = behind.c + behind.e[2] * 0.3 + down, q1 = behind.c + behind.e[2] * 1.4 + down;
  FillPolygon(img, {P(q0), P(q1), P(q1 + Vec2{0, 150}), P(q0 + Vec2{0, 150})}, 175);
  for (const bool cut_faces : {true, false}) {
    GestaltOptions o;
    o.cubes.cut_faces = cut_faces;
    Tree t(img, o);
    t.tree.Run(Budget::Cycles(kManyCycles));
    EXPECT_EQ(MatchingCubes(t.tree, behind, /*need_three_faces=*/true), cut_faces ? 1 : 0)
        << "cut_faces " << cut_faces;
    // The unmasked three-face cubes there are way 6's: they carry the faces they were seen with.
    for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
      const CubeId id(i);
      if (t.tree.cubes().masked(id) || Evidence(t.tree.cubes().kind(id)) == 0) continue;
      if (Distance(t.tree.cubes().geometry(id).v[0], behind.c) > kVertexTolerancePx) continue;
      EXPECT_NE(t.tree.cubes().seen_faces(id), nullptr);
    }
    ExpectColumnsInSync(t.tree.cubes());
  }
}

// RectangleOptions::crossings: a line across a quadrilateral, from one side to the opposite
// one and away from the sides it runs along, crosses it; one near a side (a thin top's front
// edge), a short one, or one at an angle does not.
TEST(Rectangles, ALineFromSideToSideCrossesARectangle) {
  const RectangleOptions o;
  const std::array<Vec2, 4> quad = {Vec2{100, 100}, Vec2{300, 100}, Vec2{300, 200}, Vec2{100, 200}};
  EXPECT_TRUE(CrossesRectangle(quad, {200, 102}, {201, 198}, o));   // down the middle
  EXPECT_TRUE(CrossesRectangle(quad, {160, 95}, {160, 205}, o));    // beyond both sides
  EXPECT_TRUE(CrossesRectangle(quad, {105, 150}, {295, 151}, o));   // across the other way
  EXPECT_FALSE(CrossesRectangle(quad, {105, 112}, {295, 112}, o));  // 0.12 of the height
  EXPECT_FALSE(CrossesRectangle(quad, {200, 110}, {200, 140}, o));  // 0.3 of the height
  EXPECT_FALSE(CrossesRectangle(quad, {150, 100}, {250, 200}, o));  // 45 degrees
  EXPECT_FALSE(CrossesRectangle(quad, {100, 100}, {100, 200}, o));  // its own side
  RectangleOptions lax = o;
  lax.crossing_min_cover = 0.25;
  EXPECT_TRUE(CrossesRectangle(quad, {200, 110}, {200, 140}, lax));
}

// Two panels side by side on one baseline (two boxes' fronts, two floor tiles): the rectangle
// around both, closed by their collinear top and bottom edges, is crossed by the edge between
// them; each panel alone is not.
TEST(GestaltTree, TheRectangleAroundTwoPanelsSideBySideIsCrossed) {
  cv::Mat img = FlatImage({640, 480}, 40);
  DrawFace(img, {180, 160}, {140, 0}, {0, 150}, 160);
  DrawFace(img, {320, 160}, {140, 0}, {0, 150}, 100);
  for (const bool crossings : {true, false}) {
    SCOPED_TRACE(crossings);
    GestaltOptions o;
    o.rectangles.crossings = crossings;
    Tree t(img, o);
    t.tree.Run(Budget::Cycles(kManyCycles));
    const RectangleStore& rects = t.tree.rectangles();
    const auto find = [&](const std::vector<Vec2>& truth) {
      for (uint32_t i = 0; i < rects.Size(); ++i) {
        bool all = true;
        for (int q = 0; q < 4; ++q) {
          all =
              all && NearestDistance(truth, rects.corner(RectangleId(i), q)) <= kVertexTolerancePx;
        }
        if (all) return static_cast<int>(i);
      }
      return -1;
    };
    const int both = find({{180, 160}, {460, 160}, {460, 310}, {180, 310}});
    const int left = find({{180, 160}, {320, 160}, {320, 310}, {180, 310}});
    const int right = find({{320, 160}, {460, 160}, {460, 310}, {320, 310}});
    ASSERT_GE(both, 0);
    ASSERT_GE(left, 0);
    ASSERT_GE(right, 0);
    EXPECT_EQ(rects.crossed(RectangleId(static_cast<uint32_t>(both))), crossings);
    EXPECT_FALSE(rects.crossed(RectangleId(static_cast<uint32_t>(left))));
    EXPECT_FALSE(rects.crossed(RectangleId(static_cast<uint32_t>(right))));
    ExpectColumnsInSync(rects);
  }
}

// Two faces meet at an edge: their inner corners coincide. Two rectangles on either side of
// one line whose corners along it lie `shift` px apart make a flap while the gap penalty takes
// at most (1 - FlapOptions::min_sig_fraction) of their sig, and none beyond.
TEST(FlapFormer, FacesWhoseCornersLieFarApartMakeNoFlap) {
  const auto flaps = [](double shift, double min_sig_fraction) {
    ClosureStore closures;
    for (uint32_t line = 0; line < 8; line += 4) {
      std::vector<ClosureStep> steps;
      for (uint32_t k = 0; k < 4; ++k) steps.push_back({line + k, JunctionType::kL, k, 0, 0, 0});
      closures.Append(steps, 1);
    }
    RectangleStore rects;  // sig = support 5 x parallelity 40 = 200 each
    const uint32_t none = 0xFFFFFFFFu;
    rects.Append(ClosureId(0), {Vec2{100, 240}, {540, 240}, {520, 140}, {120, 140}},
                 {none, none, none, none}, 40, 5);
    const RectangleId below = rects.Append(
        ClosureId(1),
        {Vec2{100 + shift, 240}, {540 + shift, 240}, {520 + shift, 340}, {120 + shift, 340}},
        {none, none, none, none}, 40, 5);
    FlapOptions o;
    o.min_sig_fraction = min_sig_fraction;
    FlapFormer former;
    former.Prepare(o);
    std::vector<FlapId> created;
    former.OnRectangle(closures, rects, below, created);
    return former.flaps().Size();
  };
  // 5 px/px x 10 px of gap takes 50 of 400; 90 px take it all (sig 0, as the reference keeps).
  EXPECT_EQ(flaps(10, 0.75), 1u);
  EXPECT_EQ(flaps(90, 0.75), 0u);
  EXPECT_EQ(flaps(90, 0), 1u);
}

// A box seen face-on from about its top's height: the top is a thin strip whose sides
// continue the front's straight, so only FlapOptions::thin_face_fraction lets the two faces
// make a flap -- and only upright (top above, front hanging from the common edge), which a
// floor's foreshortened tiles in other positions are not.
TEST(FlapFormer, AThinTopAboveAnUprightFaceNeedsNoBend) {
  // inner[0], inner[1] (the common edge), then each face's outer corners next to them.
  const auto flap = [](Vec2 a, Vec2 b, Vec2 thin, Vec2 thick) {
    FlapGeometry g;
    g.inner = {a, b};
    g.outer[0] = {a + thin, b + thin};
    g.outer[1] = {a + thick, b + thick};
    return g;
  };
  const FlapOptions o;
  const Vec2 a{300, 200}, b{400, 200};
  EXPECT_TRUE(TopSeenFromItsHeight(flap(a, b, {0, -12}, {0, 90}), o));
  EXPECT_TRUE(TopSeenFromItsHeight(flap(a, b, {2, -12}, {-3, 90}), o));   // a little perspective
  EXPECT_FALSE(TopSeenFromItsHeight(flap(a, b, {0, 12}, {0, -90}), o));   // thin face below
  EXPECT_FALSE(TopSeenFromItsHeight(flap(a, b, {0, -40}, {0, 90}), o));   // not thin
  EXPECT_FALSE(TopSeenFromItsHeight(flap(a, b, {0, -12}, {50, 90}), o));  // front leans 29 deg
  // The same faces turned by 90 degrees: a thin strip beside a face.
  EXPECT_FALSE(TopSeenFromItsHeight(flap({300, 200}, {300, 300}, {-12, 0}, {90, 0}), o));
  FlapOptions off;
  off.thin_face_fraction = 0;
  EXPECT_FALSE(TopSeenFromItsHeight(flap(a, b, {0, -12}, {0, 90}), off));
}

TEST(GestaltTree, AFaceOnBoxWithAThinTopGivesATwoFaceCube) {
  cv::Mat img = FlatImage({640, 480}, 40);
  FillPolygon(img, {{260, 190}, {380, 190}, {380, 300}, {260, 300}}, 90);   // front
  FillPolygon(img, {{261, 175}, {379, 175}, {380, 190}, {260, 190}}, 170);  // top, 15 px
  const auto two_face_cubes = [&](double thin_face_fraction) {
    GestaltOptions o;
    o.flaps.thin_face_fraction = thin_face_fraction;
    return UnmaskedTwoFaceCubes(img, o);
  };
  EXPECT_EQ(two_face_cubes(0), 0);
  EXPECT_EQ(two_face_cubes(FlapOptions{}.thin_face_fraction), 1);
}

TEST(FlapFormer, AFaceInsideItsSilhouetteBelowAThinStripMakesAFlap) {
  const auto quad = [](double x0, double y0, double x1, double y1) {
    return std::array<Vec2, 4>{Vec2{x0, y0}, Vec2{x1, y0}, Vec2{x1, y1}, Vec2{x0, y1}};
  };
  const FlapOptions o;
  const auto front = quad(300, 200, 400, 290);
  FlapGeometry geo;
  double gap = -1;
  ASSERT_TRUE(NestedThinTop(front, quad(300, 188, 400, 290), o, geo, gap));
  // The common edge is the front's top side; the strip's far corners are the silhouette's.
  EXPECT_NEAR(geo.inner[0].y, 200, 1e-9);
  EXPECT_NEAR(geo.inner[1].y, 200, 1e-9);
  EXPECT_NEAR(std::abs(geo.inner[0].x - geo.inner[1].x), 100, 1e-9);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(geo.outer[0][k].y, 290, 1e-9);
    EXPECT_NEAR(geo.outer[1][k].y, 188, 1e-9);
    EXPECT_NEAR(geo.outer[1][k].x, geo.inner[k].x, 1e-9);
  }
  EXPECT_NEAR(gap, 0, 1e-9);
  // The silhouette's corners in the other sense and from another start: the same flap.
  const auto outer = quad(300, 188, 400, 290);
  EXPECT_TRUE(NestedThinTop(front, {outer[2], outer[1], outer[0], outer[3]}, o, geo, gap));
  EXPECT_FALSE(NestedThinTop(front, quad(300, 160, 400, 290), o, geo, gap));  // not thin
  EXPECT_FALSE(NestedThinTop(front, quad(300, 200, 400, 302), o, geo, gap));  // strip below
  EXPECT_FALSE(NestedThinTop(front, quad(300, 199, 400, 290), o, geo, gap));  // no strip
  EXPECT_FALSE(NestedThinTop(quad(300, 188, 400, 290), front, o, geo, gap));  // face outside
  // The silhouette's sides bend away from the face's (6 deg): two faces side by side.
  EXPECT_FALSE(NestedThinTop(
      front, {Vec2{290, 188}, Vec2{410, 188}, Vec2{400, 290}, Vec2{300, 290}}, o, geo, gap));
  FlapOptions off;
  off.nested_tops = false;
  EXPECT_FALSE(NestedThinTop(front, quad(300, 188, 400, 290), off, geo, gap));
}

// A face-on box whose top is a 6 px strip: its sides are too short for lines
// (LineOptions::min_length_px), so the top has no closure of its own, but the box's
// silhouette holds it (FlapOptions::nested_tops). A standing cylinder's outline under its
// flat cap nests the same way; its body is shaded across (CubeOptions::max_front_shading).
// (The front is 40 px high: the silhouette's corners must lie further from the front's than
// RectangleOptions' duplicate tolerance, a tenth of the shortest side.)
TEST(GestaltTree, AFaceOnBoxWhoseTopIsTooThinForLinesGivesATwoFaceCube) {
  const auto image = [](bool shaded) {
    cv::Mat img = FlatImage({640, 480}, 40);
    FillPolygon(img, {{260, 190}, {380, 190}, {380, 230}, {260, 230}}, 90);  // front
    if (shaded) {  // 0.7 grey levels per pixel across, as a lit cylinder's body
      for (int x = 261; x < 380; ++x) {
        cv::line(img, {x, 191}, {x, 229}, cv::Scalar(50 + (x - 260) * 0.7), 1);
      }
    }
    FillPolygon(img, {{260, 184}, {380, 184}, {380, 190}, {260, 190}}, 170);  // top, 6 px
    return img;
  };
  const auto two_face_cubes = [&](bool shaded, bool nested_tops, double max_front_shading) {
    GestaltOptions o;
    o.flaps.nested_tops = nested_tops;
    o.cubes.max_front_shading = max_front_shading;
    return UnmaskedTwoFaceCubes(image(shaded), o);
  };
  const double bar = CubeOptions{}.max_front_shading;
  EXPECT_EQ(two_face_cubes(false, false, bar), 0);
  EXPECT_EQ(two_face_cubes(false, true, bar), 1);
  EXPECT_EQ(two_face_cubes(true, true, bar), 0);
  EXPECT_EQ(two_face_cubes(true, true, 1e9), 1);
}

// Two faces on a floor whose grid line (drawn as a thin light line) runs on from both ends of
// their common edge: a fold between a cuboid's faces ends there (CubeOptions::fold_extension).
// Without the grid line the same faces keep their two-face cube.
TEST(GestaltTree, AFoldThatRunsOnGivesNoTwoFaceCube) {
  const Vec2 c{320, 160};
  const auto image = [&](bool grid_line) {
    cv::Mat img = FlatImage({640, 480}, 40);
    if (grid_line) cv::line(img, {320, 0}, {320, 479}, cv::Scalar(120), 3);
    DrawFace(img, c, {0, 150}, {-120, -20}, 150);
    DrawFace(img, c, {0, 150}, {110, -25}, 90);
    return img;
  };
  const auto two_face_cubes = [&](const cv::Mat& img, double fold_extension) {
    GestaltOptions o;
    o.cubes.fold_extension = fold_extension;
    return UnmaskedTwoFaceCubes(img, o);
  };
  const double on = CubeOptions{}.fold_extension;
  EXPECT_GE(two_face_cubes(image(false), on), 1);
  EXPECT_EQ(two_face_cubes(image(true), on), 0);
  EXPECT_GE(two_face_cubes(image(true), 0), 1);
  // The store says why: every two-face cube it marks is invalid, and the grid line marks one.
  Tree t(image(true), GestaltOptions{});
  t.tree.Run(Budget::Cycles(kManyCycles));
  int marked = 0;
  for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
    const CubeId id(i);
    if (!t.tree.cubes().fold_runs_on(id)) continue;
    ++marked;
    EXPECT_FALSE(t.tree.cubes().valid(id));
  }
  EXPECT_GE(marked, 1);
}

// The same two faces as thin dark lines painted on a flat floor (a tiled floor's grout): the
// lines make the flap, but no cuboid's faces end in lines, only in steps of brightness
// (CubeOptions::min_edge_step). The filled faces keep their two-face cube.
TEST(GestaltTree, PaintedLinesGiveNoTwoFaceCube) {
  const Vec2 c{320, 160}, down{0, 150}, left{-120, -20}, right{110, -25};
  const auto run = [&](const cv::Mat& img, double min_edge_step) {
    GestaltOptions o;
    o.cubes.min_edge_step = min_edge_step;
    Tree t(img, o);
    GestaltTree& tree = t.tree;
    tree.Run(Budget::Cycles(kManyCycles));
    int two_faces = 0;
    for (uint32_t i = 0; i < tree.cubes().Size(); ++i) {
      const CubeId id(i);
      if (tree.cubes().kind(id) != CubeKind::kTwoFaces) continue;
      if (min_edge_step > 0) {
        EXPECT_GE(tree.cubes().edge_step(id), 0);  // measured
        // Invalid exactly when the flap's edges are not steps enough (or its fold runs on).
        EXPECT_EQ(tree.cubes().valid(id),
                  tree.cubes().edge_step(id) >= min_edge_step && !tree.cubes().fold_runs_on(id));
      }
      two_faces += tree.cubes().masked(id) ? 0 : 1;
    }
    return std::pair{tree.flaps().Size(), two_faces};
  };
  cv::Mat painted = FlatImage({640, 480}, 170);
  for (const auto& [a, b] : std::vector<std::pair<Vec2, Vec2>>{{c, c + down},
                                                               {c, c + left},
                                                               {c + down, c + down + left},
                                                               {c + left, c + left + down},
                                                               {c, c + right},
                                                               {c + down, c + down + right},
                                                               {c + right, c + right + down}}) {
    cv::line(painted, P(a), P(b), cv::Scalar(90), 3, cv::LINE_AA);
  }
  cv::GaussianBlur(painted, painted, cv::Size(0, 0), 0.7);
  AddGaussianNoise(painted, 2.0, 5);
  const auto [painted_flaps, painted_cubes] = run(painted, CubeOptions{}.min_edge_step);
  EXPECT_GE(painted_flaps, 1u);
  EXPECT_EQ(painted_cubes, 0);
  EXPECT_GE(run(painted, 0).second, 1);  // without the test
  cv::Mat filled = FlatImage({640, 480}, 40);
  DrawFace(filled, c, down, left, 150);
  DrawFace(filled, c, down, right, 90);
  EXPECT_GE(run(filled, CubeOptions{}.min_edge_step).second, 1);
}

// Way 5: a box of one colour shows no inner edges, only its hexagonal silhouette.
TEST(GestaltTree, UniformlyColouredCubeGivesASilhouetteCube) {
  cv::Mat img = FlatImage({640, 480}, 40);
  const DrawnCube k = StandardCube({330, 250});
  DrawCube(img, k, {150, 150, 150});
  Tree t(img);
  t.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_EQ(t.tree.rectangles().Size(), 0u);  // no face has edges of its own
  ASSERT_EQ(MatchingCubes(t.tree, k, /*need_three_faces=*/false), 1);
  for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
    const CubeId id(i);
    if (t.tree.cubes().masked(id)) continue;
    EXPECT_EQ(t.tree.cubes().kind(id), CubeKind::kSilhouette);
    // C is one of the two points the parallelograms predict: the drawn vertex or its mirror.
    const Vec2 mirror = k.c + k.e[0] + k.e[1] + k.e[2];
    EXPECT_LE(std::min(Distance(t.tree.cubes().geometry(id).v[0], k.c),
                       Distance(t.tree.cubes().geometry(id).v[0], mirror)),
              kVertexTolerancePx);
  }
  ExpectColumnsInSync(t.tree.cubes());
}

// A hexagon whose opposite sides are not parallel is no cuboid's silhouette, nor is a disc
// (its outline's chords leave the edgels).
TEST(GestaltTree, OtherHexagonsAndDiscsGiveNoSilhouetteCube) {
  cv::Mat img = FlatImage({640, 480}, 40);
  // One pair of opposite sides 21 deg apart, one 2.9 times the other.
  FillPolygon(img, {{100, 200}, {150, 110}, {300, 110}, {350, 200}, {345, 235}, {150, 290}}, 160);
  cv::ellipse(img, cv::Point(470, 240), cv::Size(90, 60), 20, 0, 360, cv::Scalar(160), cv::FILLED,
              cv::LINE_AA);
  Tree t(img);
  t.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GT(t.tree.closures().Size(), 0u);
  EXPECT_EQ(UnmaskedCubes(t.tree), 0);
}

TEST(GestaltTree, FlatImageAndNoiseGiveNoCube) {
  {
    Tree t(FlatImage({320, 240}, 128));
    t.tree.Run(Budget::Cycles(kManyCycles));
    EXPECT_EQ(t.tree.cubes().Size(), 0u);
  }
  cv::Mat noise = FlatImage({320, 240}, 128);
  AddGaussianNoise(noise, 12.0, 7);
  Tree t(noise);
  t.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_EQ(UnmaskedCubes(t.tree), 0);
}

TEST(GestaltTree, MaskingKeepsTheStrongerOfTwoOverlappingRectangles) {
  RectangleStore store;
  const std::array<Vec2, 4> a = {Vec2{100, 100}, Vec2{200, 100}, Vec2{200, 200}, Vec2{100, 200}};
  const std::array<Vec2, 4> b = {Vec2{105, 104}, Vec2{204, 102}, Vec2{203, 203}, Vec2{102, 201}};
  const std::array<Vec2, 4> far = {Vec2{400, 100}, Vec2{500, 100}, Vec2{500, 200}, Vec2{400, 200}};
  const RectangleId weak = store.Append(ClosureId(0), a, {0, 1, 2, 3}, 50.0, 4.0);
  const RectangleId strong = store.Append(ClosureId(1), b, {4, 5, 6, 7}, 80.0, 9.0);
  const RectangleId alone = store.Append(ClosureId(2), far, {8, 9, 10, 11}, 10.0, 1.0);
  EXPECT_EQ(store.masked_by(weak), strong);
  EXPECT_FALSE(store.masked(strong));
  EXPECT_FALSE(store.masked(alone));
  ExpectColumnsInSync(store);
}

TEST(GestaltTree, MaskingKeepsTheStrongerOfTwoOverlappingCubes) {
  CubeStore store;
  const auto geo = [](Vec2 c) { return Layout(StandardCube(c)); };
  const uint32_t none = CubeId::kInvalid;
  const CubeId strong =
      store.Append(CubeKind::kThreeFlaps, geo({300, 200}), {0, 1, 2}, none, 0.1, 1.0, 900.0, true);
  const CubeId weak = store.Append(CubeKind::kTwoFaces, geo({306, 203}), {3, none, none}, none, 0.0,
                                   1.0, 300.0, true);
  EXPECT_EQ(store.masked_by(weak), strong);
  EXPECT_FALSE(store.masked(strong));
  // An invalid cube (failed the geometry tests) masks nobody and is itself masked.
  const CubeId invalid = store.Append(CubeKind::kThreeFlaps, geo({300, 200}), {4, 5, 6}, none, 3.5,
                                      1.0, 5000.0, false);
  EXPECT_TRUE(store.masked(invalid));
  EXPECT_FALSE(store.masked(strong));
}

TEST(Geometry, ConvexIntersectionAreaOfSquaresInEitherOrientation) {
  const std::vector<Vec2> a = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const std::vector<Vec2> b = {{5, 2}, {15, 2}, {15, 12}, {5, 12}};
  const std::vector<Vec2> b_reversed(b.rbegin(), b.rend());
  const std::vector<Vec2> inside = {{2, 2}, {4, 2}, {4, 4}, {2, 4}};
  const std::vector<Vec2> apart = {{20, 0}, {30, 0}, {30, 10}, {20, 10}};
  const auto area = [](const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
    return ConvexIntersectionArea<16>(p, q);
  };
  EXPECT_NEAR(area(a, b), 40, 1e-9);
  EXPECT_NEAR(area(a, b_reversed), 40, 1e-9);
  EXPECT_NEAR(area(b_reversed, a), 40, 1e-9);
  EXPECT_NEAR(area(a, inside), 4, 1e-9);
  EXPECT_NEAR(area(inside, a), 4, 1e-9);
  EXPECT_NEAR(area(a, apart), 0, 1e-9);
  EXPECT_NEAR(area(a, {{0, 0}, {10, 0}}), 0, 1e-9);  // not a polygon
}

// A small box beside a big one, with its centre inside the big one's radius (the reference's
// test) but its outline over a tenth of the big one's: a different box, not masked
// (CubeOptions::mask_overlap). The big one's weaker copy a few px off is masked either way.
TEST(GestaltTree, MaskingSparesABoxBesideAStrongerOne) {
  const auto geo = [](Vec2 c, double scale) {
    const DrawnCube k = StandardCube(c, scale);
    CubeGeometry g = Layout(k);
    g.v[7] = k.c + k.e[0] + k.e[1] + k.e[2];  // the hidden vertex
    return g;
  };
  const uint32_t none = CubeId::kInvalid;
  for (const double overlap : {CubeOptions{}.mask_overlap, 0.0}) {
    CubeStore store;
    store.set_mask_overlap(overlap);
    const CubeId small = store.Append(CubeKind::kThreeFlaps, geo({400, 200}, 0.5), {0, 1, 2}, none,
                                      0.1, 1.0, 900.0, true);
    const CubeId big = store.Append(CubeKind::kTwoFaces, geo({300, 200}, 1.0), {3, none, none},
                                    none, 0.0, 1.0, 600.0, true);
    const CubeId copy = store.Append(CubeKind::kTwoFaces, geo({305, 203}, 1.0), {4, none, none},
                                     none, 0.0, 1.0, 300.0, true);
    ASSERT_LT(Distance(store.centre(small), store.centre(big)), store.radius(big));
    EXPECT_FALSE(store.masked(small));
    if (overlap > 0) {
      EXPECT_FALSE(store.masked(big)) << "masked by " << store.masked_by(big).value;
    } else {
      EXPECT_EQ(store.masked_by(big), small);  // the reference's rule
    }
    EXPECT_TRUE(store.masked(copy));
    ExpectColumnsInSync(store);
  }
}

// A cube with a cut face (way 6) is masked, and masks, by the faces it was seen with: the
// stronger box in front, which holds its hidden part, does not mask it, and it masks weaker
// copies of itself.
TEST(GestaltTree, MaskingMeasuresACutFaceCubeOnItsSeenFaces) {
  const DrawnCube k = StandardCube({250, 230});
  CubeGeometry behind = Layout(k);
  behind.v[7] = k.c + k.e[0] + k.e[1] + k.e[2];
  const auto face = [](Vec2 c, Vec2 a, Vec2 b) {
    return std::array<Vec2, 4>{c, c + a, c + a + b, c + b};
  };
  // The left and top faces, and the first 0.3 of the right one.
  const Vec2 q0 = k.c + k.e[2] * 0.3;
  const SeenFaces seen = {face(k.c, k.e[0], k.e[1]), face(k.c, k.e[1], k.e[2]),
                          face(k.c, k.e[2] * 0.3, k.e[0])};
  // In front: a box whose left face starts at q0 and whose top rises less steeply than the
  // hidden box's fold, so it covers the rest of the right face and none of the seen faces.
  const DrawnCube front_k{q0 + Vec2{60, 10}, {Vec2{0, 140}, Vec2{-60, -10}, Vec2{90, -30}}};
  CubeGeometry front = Layout(front_k);
  front.v[7] = front_k.c + front_k.e[0] + front_k.e[1] + front_k.e[2];
  const uint32_t none = CubeId::kInvalid;
  for (const bool with_faces : {true, false}) {
    CubeStore store;
    // The hidden 0.7 of the right face is a quarter of the outline: mask at a fifth.
    store.set_mask_overlap(0.2);
    const CubeId strong =
        store.Append(CubeKind::kThreeFlaps, front, {0, 1, 2}, none, 0.1, 1.0, 3000.0, true);
    const CubeId cut = store.Append(CubeKind::kClosedFlap, behind, {3, 4, none}, none, 0.1, 1.0,
                                    900.0, true, -1, false, -1, with_faces ? &seen : nullptr);
    EXPECT_EQ(store.masked_by(cut) == strong, !with_faces) << "with_faces " << with_faces;
    EXPECT_EQ(store.seen_faces(cut) != nullptr, with_faces);
    ExpectColumnsInSync(store);
  }
  // Without the box in front: the cut-face cube masks a weaker two-face copy of itself, which
  // its seen faces cover by 0.75, and a weaker cut-face copy a pixel off, by their faces.
  CubeStore store;
  const CubeId cut = store.Append(CubeKind::kClosedFlap, behind, {3, 4, none}, none, 0.1, 1.0,
                                  900.0, true, -1, false, -1, &seen);
  const CubeId copy =
      store.Append(CubeKind::kTwoFaces, behind, {5, none, none}, none, 0.0, 1.0, 300.0, true);
  EXPECT_EQ(store.masked_by(copy), cut);
  SeenFaces shifted = seen;
  for (auto& quad : shifted) {
    for (Vec2& p : quad) p = p + Vec2{1, 0};
  }
  CubeGeometry behind_shifted = behind;
  for (Vec2& p : behind_shifted.v) p = p + Vec2{1, 0};
  const CubeId cut_copy = store.Append(CubeKind::kClosedFlap, behind_shifted, {6, 7, none}, none,
                                       0.1, 1.0, 800.0, true, -1, false, -1, &shifted);
  EXPECT_EQ(store.masked_by(cut_copy), cut);
  ExpectColumnsInSync(store);
}

// Across classes: a two-face cube where a cylinder stands is that cylinder (its body and cap
// found as two faces); a three-face cube there, or a two-face cube elsewhere, stays.
TEST(GestaltTree, CylindersClaimTheWeakestCubesOnTheirPlace) {
  CubeStore cubes;
  CylinderStore cylinders;
  const uint32_t none = CubeId::kInvalid;
  const auto geo = [](Vec2 c) {
    const DrawnCube k = StandardCube(c, 0.5);
    CubeGeometry g = Layout(k);
    g.v[7] = k.c + k.e[0] + k.e[1] + k.e[2];  // the hidden vertex
    return g;
  };
  const CubeId on = cubes.Append(CubeKind::kTwoFaces, geo({300, 200}), {0, none, none}, none, 0.0,
                                 1.0, 300.0, true);
  const CubeId strong =
      cubes.Append(CubeKind::kThreeFlaps, geo({520, 220}), {1, 2, 3}, none, 0.1, 1.0, 200.0, true);
  const CubeId away = cubes.Append(CubeKind::kTwoFaces, geo({100, 400}), {4, none, none}, none, 0.0,
                                   1.0, 300.0, true);
  // A cylinder over each of the first two cubes' boxes: caps at its top and bottom.
  for (const CubeId c : {on, strong}) {
    Box box;
    for (const Vec2& p : cubes.geometry(c).v) box.Add(p);
    const double cx = (box.x0 + box.x1) / 2, w = (box.x1 - box.x0) / 2;
    cylinders.Append(CylinderKind::kOneCap, Ellipse{cx, box.y0 + 8, w, 8, 0},
                     Ellipse{cx, box.y1 - 8, w, 8, 0}, 0, none, 0, 1, 0.1f, 1.0f, 100.0f);
  }
  for (const CubeId c : {on, strong, away}) EXPECT_FALSE(cubes.masked(c));
  ClaimByCylinders(cubes, cylinders, {}, CubeOptions{}.cylinder_overlap);
  EXPECT_TRUE(cubes.masked(on));
  EXPECT_EQ(cubes.claimed_by(on), 0u);
  EXPECT_FALSE(cubes.masked(strong));
  EXPECT_FALSE(cubes.masked(away));
  for (uint32_t k = 0; k < cylinders.Size(); ++k) EXPECT_FALSE(cylinders.masked(CylinderId(k)));
  // The same cylinders on cap candidates: they claim no cube, and the three-face cube on its
  // place claims its cylinder instead; the two-face cube, as weak as the cylinder on it, does
  // not (CubeOptions::weak_cubes_claim), unless asked to.
  const std::vector<uint8_t> weak = {1, 1};
  ClaimByCylinders(cubes, cylinders, weak, CubeOptions{}.cylinder_overlap);
  for (const CubeId c : {on, strong, away}) EXPECT_FALSE(cubes.masked(c));
  EXPECT_EQ(cylinders.claimed_by_cube(CylinderId(0)), CubeId::kInvalid);
  EXPECT_EQ(cylinders.claimed_by_cube(CylinderId(1)), strong.value);
  EXPECT_FALSE(cylinders.masked(CylinderId(0)));
  EXPECT_TRUE(cylinders.masked(CylinderId(1)));
  ClaimByCylinders(cubes, cylinders, weak, CubeOptions{}.cylinder_overlap,
                   /*weak_cubes_claim=*/true);
  for (const CubeId c : {on, strong, away}) EXPECT_FALSE(cubes.masked(c));
  EXPECT_EQ(cylinders.claimed_by_cube(CylinderId(0)), on.value);
  EXPECT_EQ(cylinders.claimed_by_cube(CylinderId(1)), strong.value);
  EXPECT_TRUE(cylinders.masked(CylinderId(0)));
  // Redone from scratch: strong again, the claims are as at first.
  ClaimByCylinders(cubes, cylinders, {}, CubeOptions{}.cylinder_overlap);
  EXPECT_TRUE(cubes.masked(on));
  EXPECT_FALSE(cylinders.masked(CylinderId(0)));
  ExpectColumnsInSync(cubes);
}

TEST(GestaltTree, CubeGeometryTestsRejectSkewAndExtremeProportions) {
  CubeOptions o;
  const auto layout = Layout;
  double par = 0, ratio = 0;
  CubeGeometry good = layout(StandardCube({300, 200}));
  EXPECT_TRUE(CubeFormer::Measure(o, good, par, ratio));
  EXPECT_NEAR(par, 0.0, 1e-9);  // a parallel projection: all parallel edges parallel
  // Hidden vertex: 0.9 of each edge from the far corners.
  const DrawnCube k = StandardCube({300, 200});
  const Vec2 expected = k.c + (k.e[0] + k.e[1] + k.e[2]) * ((2.0 + 0.9) / 3.0);
  EXPECT_NEAR(good.v[7].x, expected.x, 1e-9);
  EXPECT_NEAR(good.v[7].y, expected.y, 1e-9);
  // Edges 10 times longer in one direction: masked by the proportion test.
  DrawnCube thin = k;
  thin.e[0] = thin.e[0] * 10.0;
  CubeGeometry long_one = layout(thin);
  EXPECT_FALSE(CubeFormer::Measure(o, long_one, par, ratio));
  EXPECT_GT(ratio, o.max_ratio);
  // A far corner moved off the parallelogram: parallelity grows past the bound.
  CubeGeometry skew = layout(k);
  skew.v[4] = skew.v[4] + Vec2{60, -70};
  skew.v[5] = skew.v[5] + Vec2{-50, 80};
  skew.v[6] = skew.v[6] + Vec2{70, 60};
  EXPECT_FALSE(CubeFormer::Measure(o, skew, par, ratio));
}

TEST(GestaltTree, SameSeedAndCyclesGiveTheSameCubes) {
  cv::Mat img = FlatImage({640, 480}, 40);
  DrawCube(img, StandardCube({200, 200}, 0.8), {140, 210, 90});
  DrawCube(img, StandardCube({470, 300}, 0.7), {120, 190, 70});
  AddGaussianNoise(img, 3.0, 11);
  const auto run = [&](uint64_t seed) {
    Tree t(img, seed);
    t.tree.Run(Budget::Cycles(15000));
    std::vector<double> out;
    for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
      const CubeId id(i);
      out.push_back(t.tree.cubes().sig(id));
      out.push_back(t.tree.cubes().masked(id) ? 1 : 0);
      for (const Vec2& v : t.tree.cubes().geometry(id).v) {
        out.push_back(v.x);
        out.push_back(v.y);
      }
    }
    out.push_back(t.tree.closures().Size());
    out.push_back(t.tree.rectangles().Size());
    out.push_back(t.tree.flaps().Size());
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_FALSE(run(5).empty());
}

// Quality must not fall as the budget grows: on a scene of several drawn cubes, the number of
// cubes found (unmasked, at their drawn vertices) never drops from one cycle budget to the next,
// and every cube hypothesis of a shorter run exists, unchanged, in the longer one.
TEST(GestaltTree, MoreCyclesNeverLoseACube) {
  cv::Mat img = FlatImage({640, 480}, 50);
  const std::vector<DrawnCube> cubes = {
      StandardCube({140, 150}, 0.7), StandardCube({470, 140}, 0.6), StandardCube({300, 330}, 0.8)};
  DrawCube(img, cubes[0], {150, 220, 100});
  DrawCube(img, cubes[1], {130, 200, 80});
  DrawCube(img, cubes[2], {160, 230, 110});
  AddGaussianNoise(img, 2.0, 3);
  for (const uint64_t seed : {1u, 2u, 3u}) {
    int previous_found = 0;
    std::vector<std::array<Vec2, 8>> previous_cubes;
    for (const int64_t cycles : {2000, 4000, 8000, 16000, 32000}) {
      Tree t(img, seed);
      t.tree.Run(Budget::Cycles(cycles));
      int found = 0;
      for (const DrawnCube& k : cubes) found += MatchingCubes(t.tree, k, false) > 0 ? 1 : 0;
      EXPECT_GE(found, previous_found) << "seed " << seed << ", " << cycles << " cycles";
      previous_found = found;
      ASSERT_GE(t.tree.cubes().Size(), previous_cubes.size());
      for (std::size_t i = 0; i < previous_cubes.size(); ++i) {
        const auto& v = t.tree.cubes().geometry(CubeId(static_cast<uint32_t>(i))).v;
        for (int q = 0; q < 8; ++q) {
          EXPECT_EQ(v[q].x, previous_cubes[i][q].x);
          EXPECT_EQ(v[q].y, previous_cubes[i][q].y);
        }
      }
      previous_cubes.clear();
      for (uint32_t i = 0; i < t.tree.cubes().Size(); ++i) {
        previous_cubes.push_back(t.tree.cubes().geometry(CubeId(i)).v);
      }
    }
    EXPECT_EQ(previous_found, 3) << "seed " << seed;
  }
}

}  // namespace
}  // namespace gestalt
