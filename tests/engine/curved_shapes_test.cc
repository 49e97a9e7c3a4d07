// Tests of the curved branch of the Gestalt tree (engine/cylinders.h, engine/cones.h) on drawn
// images: a standing and a lying cylinder and a cone yield their shape with an outline IoU of
// at least 0.8 against the drawn silhouette (issue 6); an ellipse alone yields no cylinder;
// E-junctions attach the side lines to the cap's vertices; runs with the same cycles and seed
// give the same shapes; more cycles never lose a shape.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <span>
#include <vector>

#include "engine/gestalt_tree.h"
#include "engine/low_level.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::AddGaussianNoise;
using testing::FillPolygon;
using testing::FlatImage;
using testing::ViewOfMat;

constexpr int64_t kManyCycles = 40000;
constexpr double kMinIoU = 0.8;  // issue 6
constexpr double kPi = 3.14159265358979323846;
const cv::Size kSize(320, 260);

struct Frame {
  explicit Frame(const cv::Mat& gray, uint64_t seed = 1) : Frame(gray, GestaltOptions{}, seed) {}
  Frame(const cv::Mat& gray, GestaltOptions o, uint64_t seed = 1) {
    RunLowLevelSerial(ViewOfMat(gray), LowLevelOptions{}, low_level);
    o.lines.seed = seed;
    tree.Prepare(low_level, o);
  }
  Frame(const Frame&) = delete;
  Frame& operator=(const Frame&) = delete;
  LowLevelFrame low_level;
  GestaltTree tree;
};

std::vector<cv::Point2d> EllipsePoints(const Ellipse& e, int n = 64) {
  std::vector<cv::Point2d> p;
  for (int k = 0; k < n; ++k) {
    const Vec2 q = EllipsePoint(e, 2 * kPi * k / n);
    p.push_back({q.x, q.y});
  }
  return p;
}

std::vector<cv::Point2d> Hull(const std::vector<cv::Point2d>& p) {
  std::vector<cv::Point2f> f(p.begin(), p.end()), h;
  cv::convexHull(f, h);
  return {h.begin(), h.end()};
}

// IoU of two convex polygons, rasterised at 4x (within a percent at these sizes).
double IoU(const std::vector<cv::Point2d>& a, const std::vector<Vec2>& b) {
  constexpr int kScale = 4;
  cv::Mat ma = cv::Mat::zeros(kSize * kScale, CV_8U), mb = ma.clone();
  const auto fill = [&](cv::Mat& m, const std::vector<cv::Point2d>& poly) {
    std::vector<cv::Point> q;
    for (const auto& p : poly) {
      q.emplace_back(static_cast<int>(std::lround(p.x * kScale)),
                     static_cast<int>(std::lround(p.y * kScale)));
    }
    cv::fillConvexPoly(m, q, cv::Scalar(1));
  };
  fill(ma, a);
  std::vector<cv::Point2d> pb;
  for (const Vec2& v : b) pb.push_back({v.x, v.y});
  fill(mb, pb);
  const double inter = cv::countNonZero(ma & mb), uni = cv::countNonZero(ma | mb);
  return uni > 0 ? inter / uni : 0;
}

// A cylinder drawn as its body (the hull of both caps) and its near cap on top.
cv::Mat DrawCylinder(const Ellipse& near, const Ellipse& far, uint8_t body, uint8_t cap,
                     std::vector<cv::Point2d>& silhouette) {
  cv::Mat img = FlatImage(kSize, 200);
  std::vector<cv::Point2d> both = EllipsePoints(near);
  for (const auto& p : EllipsePoints(far)) both.push_back(p);
  silhouette = Hull(both);
  FillPolygon(img, silhouette, body);
  FillPolygon(img, EllipsePoints(near), cap);
  return img;
}

// Over the unmasked cylinders (all of them with `masked_too`).
double BestCylinderIoU(const GestaltTree& tree, const std::vector<cv::Point2d>& truth,
                       bool masked_too = false) {
  double best = 0;
  const CylinderStore& c = tree.cylinders();
  for (uint32_t i = 0; i < c.Size(); ++i) {
    if (!masked_too && c.masked(CylinderId(i))) continue;
    best = std::max(best, IoU(truth, c.Outline(CylinderId(i))));
  }
  return best;
}

double BestConeIoU(const GestaltTree& tree, const std::vector<cv::Point2d>& truth) {
  double best = 0;
  const ConeStore& c = tree.cones();
  for (uint32_t i = 0; i < c.Size(); ++i) {
    if (c.masked(ConeId(i))) continue;
    best = std::max(best, IoU(truth, c.Outline(ConeId(i))));
  }
  return best;
}

uint32_t UnmaskedCubes(const GestaltTree& tree) {
  uint32_t n = 0;
  for (uint32_t i = 0; i < tree.cubes().Size(); ++i) n += tree.cubes().masked(CubeId(i)) ? 0 : 1;
  return n;
}

uint32_t Unmasked(const CylinderStore& c) {
  uint32_t n = 0;
  for (uint32_t i = 0; i < c.Size(); ++i) n += c.masked(CylinderId(i)) ? 0 : 1;
  return n;
}

// A standing cylinder seen from above: the top cap whole, the bottom rim's front half. (With
// b = 12 px here, a / b = 3.3, the ellipse stage finds no top cap: the arcs of a flat cap whose
// lower rim meets the sides break up at the vertices; docs/RESULTS.md, "Cylinders and cones".)
TEST(Cylinders, StandingCylinderHasItsOutline) {
  const Ellipse top{160, 70, 40, 18, 0}, bottom{160, 190, 40, 18, 0};
  std::vector<cv::Point2d> truth;
  const cv::Mat img = DrawCylinder(top, bottom, 90, 150, truth);
  Frame f(img);
  ASSERT_GE(f.low_level.ellipses().Size(), 1u);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GE(f.tree.grouper().e_junctions().Size(), 2u);
  EXPECT_GE(BestCylinderIoU(f.tree, truth), kMinIoU);
  EXPECT_EQ(UnmaskedCubes(f.tree), 0u);  // its outline is no box's silhouette
}

// The same cylinder close to the camera, its bottom rim cut by the image's lower border (7 of
// its 18 px below the frame): the far rim is tested where it is in view (truth and
// hypothesis are compared inside the image, where IoU rasterises them).
TEST(Cylinders, CylinderCutByTheBorderHasItsOutline) {
  const Ellipse top{160, 92, 40, 18, 0}, bottom{160, 248, 40, 18, 0};
  std::vector<cv::Point2d> truth;
  const cv::Mat img = DrawCylinder(top, bottom, 90, 150, truth);
  Frame f(img);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GE(BestCylinderIoU(f.tree, truth), kMinIoU);
}

// A lying cylinder with its near cap toward the camera and the body receding to the left.
TEST(Cylinders, LyingCylinderHasItsOutline) {
  const Ellipse near{230, 130, 45, 26, kPi / 2}, far{100, 130, 40, 23, kPi / 2};
  std::vector<cv::Point2d> truth;
  const cv::Mat img = DrawCylinder(near, far, 70, 140, truth);
  Frame f(img);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GE(BestCylinderIoU(f.tree, truth), kMinIoU);
  EXPECT_EQ(UnmaskedCubes(f.tree), 0u);
}

// A lying cylinder seen from its side, its near cap lit: the cap and the body's edges close
// as a hexagon whose opposite sides are nearly parallel. It holds the cap's ellipse and is no
// box's silhouette (as tools/draw_scene.cc draws it).
TEST(Cylinders, CapPolygonIsNoBoxSilhouette) {
  cv::Mat img = FlatImage({640, 480}, 114);
  const Ellipse near{480, 385, 34, 16, kPi / 2}, far{330, 385, 34, 16, kPi / 2};
  std::vector<cv::Point2d> body = {{330, 351}, {480, 351}, {480, 419}, {330, 419}};
  for (const auto& p : EllipsePoints(far)) {
    if (p.x <= 330) body.push_back(p);
  }
  FillPolygon(img, Hull(body), 56);
  FillPolygon(img, EllipsePoints(near), 70);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);  // a lens's softness, as a render's
  AddGaussianNoise(img, 2.0, 1);
  Frame f(img);
  ASSERT_GE(f.low_level.ellipses().Size(), 1u);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_EQ(UnmaskedCubes(f.tree), 0u);
}

uint32_t UnmaskedOfKind(const CylinderStore& c, CylinderKind kind) {
  uint32_t n = 0;
  for (uint32_t i = 0; i < c.Size(); ++i) {
    n += !c.masked(CylinderId(i)) && c.kind(CylinderId(i)) == kind ? 1 : 0;
  }
  return n;
}

// A short lying cylinder (a drum): its caps are wider than its sides are long, and its
// silhouette is fitted as one ellipse S elongated along the axis; the near cap, a shade
// lighter than the body, shows its inner rim inside S (way 3 of engine/cylinders.h). The
// ellipse stage fits S on the rendered drums of playground-seq, not on this drawing (the inner
// rim's ends break S's arcs), so S is given to the tree as the frame's one ellipse.
const Ellipse kDrumSilhouette{160, 130, 30, 24, 24 * kPi / 180};

// The frame of `img` (blurred and noisy as a render) with `given` as its one ellipse, in
// place of the ellipse stage's; a cap candidate with no arcs is a strip (EllipseOptions).
struct GivenEllipse {
  // `arcs` and `support`: as the store records them (an ellipse with arcs is no strip).
  GivenEllipse(cv::Mat img, const Ellipse& given, bool cap_only, const GestaltOptions& options = {},
               std::span<const ArcId> arcs = {}, float support = 1.0f) {
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
    AddGaussianNoise(img, 2.0, 3);
    RunLowLevelSerial(ViewOfMat(img), LowLevelOptions{}, low_level);
    const double perimeter = 2 * kPi * std::sqrt((given.a * given.a + given.b * given.b) / 2);
    ellipses.set_cap_only(
        ellipses.Append(given, support, 1.0f, static_cast<float>(perimeter), 0.3f, arcs), cap_only);
    tree.Prepare(low_level.lines(), low_level.segments(), low_level.summary(), options, &ellipses,
                 low_level.edge_map());
    tree.Run(Budget::Cycles(kManyCycles));
  }
  LowLevelFrame low_level;
  EllipseStore ellipses;
  GestaltTree tree;
};

struct GivenSilhouette : GivenEllipse {
  explicit GivenSilhouette(cv::Mat img, const GestaltOptions& options = {})
      : GivenEllipse(std::move(img), kDrumSilhouette, false, options) {}
};

cv::Mat DrawDrum(uint8_t cap_value) {
  const Ellipse& s = kDrumSilhouette;
  cv::Mat img = FlatImage(kSize, 200);
  FillPolygon(img, EllipsePoints(s), 80);
  // The near cap: A = s.b across the axis, B = 20 px along it, at s.a - B from the centre.
  const Vec2 u = EllipseAxis(s);
  const Ellipse cap{s.cx + 10 * u.x, s.cy + 10 * u.y, s.b, 20, s.angle + kPi / 2};
  cv::Mat outer = cv::Mat::zeros(kSize, CV_8U), inner = outer.clone();
  FillPolygon(outer, EllipsePoints(s), 255);
  FillPolygon(inner, EllipsePoints(cap), 255);
  img.setTo(cv::Scalar(cap_value), outer & inner);
  return img;
}

TEST(Cylinders, DrumIsFoundByItsSilhouette) {
  const GivenSilhouette drum(DrawDrum(100));
  const CylinderStore& c = drum.tree.cylinders();
  EXPECT_EQ(UnmaskedOfKind(c, CylinderKind::kSilhouette), 1u);
  EXPECT_GE(BestCylinderIoU(drum.tree, EllipsePoints(kDrumSilhouette)), kMinIoU);
  for (uint32_t i = 0; i < c.Size(); ++i) {
    if (c.kind(CylinderId(i)) != CylinderKind::kSilhouette) continue;
    const Ellipse& near = c.cap(CylinderId(i), 0);
    EXPECT_NEAR(near.a, kDrumSilhouette.b, 1e-9);  // the caps' width is S's
    EXPECT_NEAR(near.b, 20, 2.5);                  // within a step of the B / A grid
    EXPECT_GT(Dot(Vec2{near.cx - kDrumSilhouette.cx, near.cy - kDrumSilhouette.cy},
                  EllipseAxis(kDrumSilhouette)),
              0);  // the lighter end is near
  }
  // The same silhouette without the inner rim is an ellipse alone; with way 3 off, no
  // silhouette cylinder.
  cv::Mat plain = FlatImage(kSize, 200);
  FillPolygon(plain, EllipsePoints(kDrumSilhouette), 80);
  EXPECT_EQ(Unmasked(GivenSilhouette(plain).tree.cylinders()), 0u);
  GestaltOptions off;
  off.cylinders.silhouettes = false;
  EXPECT_EQ(UnmaskedOfKind(GivenSilhouette(DrawDrum(100), off).tree.cylinders(),
                           CylinderKind::kSilhouette),
            0u);
}

// The drum's outline and inner rim with a hole printed on the near cap's face (as a letter O
// of the photos' print, whose hole's far half is an inner rim and whose near half crosses the
// face): the face must hold no edgels. (A drum with print on its cap is missed by way 3.)
TEST(Cylinders, PrintOnTheCapFaceIsNoDrum) {
  const Ellipse& s = kDrumSilhouette;
  const Vec2 u = EllipseAxis(s);
  cv::Mat img = DrawDrum(100);
  FillPolygon(img, EllipsePoints(Ellipse{s.cx + 10 * u.x, s.cy + 10 * u.y, 9, 7, s.angle}), 120);
  EXPECT_EQ(UnmaskedOfKind(GivenSilhouette(img).tree.cylinders(), CylinderKind::kSilhouette), 0u);
  GestaltOptions no_face_test;
  no_face_test.cylinders.max_cap_face_edges = 1;
  EXPECT_EQ(UnmaskedOfKind(GivenSilhouette(img, no_face_test).tree.cylinders(),
                           CylinderKind::kSilhouette),
            1u);  // what the face test removes
}

// A drum whose sides are too long for one ellipse S through its silhouette (the hull of its
// nearly round caps, 20 px apart) and too short for lines: its caps' outer halves are arcs,
// facing away from each other (way 4 of engine/cylinders.h). The body is shaded across the
// axis as a lit curved surface (or, `checkered`, printed with squares), the near cap a flat
// lighter disc.
struct DrawnDrum {
  // `occluder_x` > 0: a flat box covers the image left of it (the far cap's outer half).
  explicit DrawnDrum(bool checkered, int occluder_x = 0) {
    const Vec2 c{160, 130}, u{std::cos(0.4), std::sin(0.4)}, n{-u.y, u.x};
    const double angle = 0.4 + kPi / 2;  // the caps' major axes, across the cylinder's
    // Squares larger than the inner rim's control offsets (3.5 px), as on clutter's floors:
    // finer print puts edgels on the controls too.
    constexpr double kSquare = 10;
    near = Ellipse{c.x + 10 * u.x, c.y + 10 * u.y, 22, 19, angle};
    far = Ellipse{c.x - 10 * u.x, c.y - 10 * u.y, 22, 19, angle};
    std::vector<cv::Point2d> both = EllipsePoints(near);
    for (const auto& p : EllipsePoints(far)) both.push_back(p);
    truth = Hull(both);
    image = FlatImage(kSize, 200);
    cv::Mat mask = cv::Mat::zeros(kSize, CV_8U);
    FillPolygon(mask, truth, 255);
    for (int y = 0; y < kSize.height; ++y) {
      for (int x = 0; x < kSize.width; ++x) {
        if (mask.at<uint8_t>(y, x) == 0) continue;
        const Vec2 d = Vec2{static_cast<double>(x), static_cast<double>(y)} - c;
        // Lambert shading of the normal at this distance from the axis, light 30 degrees off.
        const double t = std::clamp(Dot(d, n) / near.a, -1.0, 1.0);
        const double lambert = std::max(0.0, std::cos(std::asin(t) - kPi / 6));
        const bool dark = (static_cast<int>(std::floor(Dot(d, u) / kSquare)) +
                           static_cast<int>(std::floor(Dot(d, n) / kSquare))) %
                              2 !=
                          0;
        image.at<uint8_t>(y, x) =
            static_cast<uint8_t>(checkered ? (dark ? 60 : 120) : 40 + 90 * lambert);
      }
    }
    FillPolygon(image, EllipsePoints(near), 170);
    if (occluder_x > 0) image(cv::Rect(0, 0, occluder_x, kSize.height)).setTo(cv::Scalar(110));
    cv::GaussianBlur(image, image, cv::Size(0, 0), 0.7);
    AddGaussianNoise(image, 2.0, 3);
  }
  Ellipse near, far;
  std::vector<cv::Point2d> truth;
  cv::Mat image;
};

// Every unmasked cylinder of `kind` has its near cap within 3 px of `near`, its near rim's arc
// and (`far_arc`) the far one's, and a smooth body.
void ExpectNearCap(const CylinderStore& c, CylinderKind kind, const Ellipse& near, bool far_arc) {
  for (uint32_t i = 0; i < c.Size(); ++i) {
    const CylinderId id(i);
    if (c.masked(id) || c.kind(id) != kind) continue;
    EXPECT_NE(c.arc(id, 0), CylinderId::kInvalid);
    EXPECT_EQ(c.arc(id, 1) != CylinderId::kInvalid, far_arc);
    const Ellipse& cap = c.cap(id, 0);
    EXPECT_LT(Distance(Vec2{cap.cx, cap.cy}, Vec2{near.cx, near.cy}), 3.0);
    EXPECT_LE(c.body_edges(id), 0.15);
  }
}

// The best outline IoU over all cylinder hypotheses, masked ones too, of `image` grouped
// with `options` for kManyCycles.
double BestCylinderIoUWith(const cv::Mat& image, const GestaltOptions& options,
                           const std::vector<cv::Point2d>& truth) {
  Frame f(image, options);
  f.tree.Run(Budget::Cycles(kManyCycles));
  return BestCylinderIoU(f.tree, truth, /*masked_too=*/true);
}

TEST(Cylinders, DrumIsFoundByItsRims) {
  const DrawnDrum drum(false);
  Frame f(drum.image);
  f.tree.Run(Budget::Cycles(kManyCycles));
  const CylinderStore& c = f.tree.cylinders();
  ASSERT_EQ(UnmaskedOfKind(c, CylinderKind::kRims), 1u);
  EXPECT_GE(BestCylinderIoU(f.tree, drum.truth), kMinIoU);
  ExpectNearCap(c, CylinderKind::kRims, drum.near, /*far_arc=*/true);
  // Without ways 4 and 5 nothing else finds it (its sides are too short for lines).
  GestaltOptions off;
  off.cylinders.rims = false;
  EXPECT_LT(BestCylinderIoUWith(drum.image, off, drum.truth), 0.5);
}

// The drum with its far end behind a box (the far cap's centre at x = 150.8): no far rim,
// so no pair of rims either; way 5 follows the sides from the near rim to the box's edge.
TEST(Cylinders, HalfHiddenDrumIsFoundByItsNearRim) {
  const DrawnDrum drum(false, /*occluder_x=*/150);
  Frame f(drum.image);
  f.tree.Run(Budget::Cycles(kManyCycles));
  const CylinderStore& c = f.tree.cylinders();
  EXPECT_EQ(UnmaskedOfKind(c, CylinderKind::kRims), 0u);
  ASSERT_EQ(UnmaskedOfKind(c, CylinderKind::kNearRim), 1u);
  // The hidden part is not guessed: the hypothesis ends at the box (the truth's hull runs
  // 10 px on).
  EXPECT_GE(BestCylinderIoU(f.tree, drum.truth), 0.6);
  ExpectNearCap(c, CylinderKind::kNearRim, drum.near, /*far_arc=*/false);
  GestaltOptions off;
  off.cylinders.near_rims = false;
  EXPECT_LT(BestCylinderIoUWith(drum.image, off, drum.truth), 0.5);
}

// The same outline and near cap over a checkered body: the rims and the inner rim are there,
// but the body is crossed by edges -- a texture, not a curved surface.
TEST(Cylinders, CheckeredBodyIsNoDrum) {
  const DrawnDrum drum(true);
  Frame f(drum.image);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_EQ(UnmaskedOfKind(f.tree.cylinders(), CylinderKind::kRims), 0u);
  GestaltOptions lax;
  lax.cylinders.max_rims_body_edges = 1;
  lax.cylinders.max_rims_body_along = 1e9;
  Frame without_body_test(drum.image, lax);
  without_body_test.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_EQ(UnmaskedOfKind(without_body_test.tree.cylinders(), CylinderKind::kRims), 1u);
}

// A standing cylinder seen from low, its top cap a strip (EllipseOptions::strips, given here
// as the frame's one cap candidate with no arcs), its body shaded across as a lit curved
// surface. The same outline with a flat, evenly lit body is a box's thin top over its front
// face: no cylinder stands on that strip (CylinderOptions::min_body_shading,
// max_shading_along).
const Ellipse kThinTop{160, 70, 14, 2.2, 0};

cv::Mat DrawThinTopped(bool shaded, std::vector<cv::Point2d>& truth) {
  const Ellipse& top = kThinTop;
  const Ellipse bottom{160, 150, 14, 2.6, 0};
  cv::Mat img = FlatImage(kSize, 150);
  std::vector<cv::Point2d> both = EllipsePoints(top);
  for (const auto& p : EllipsePoints(bottom)) both.push_back(p);
  truth = Hull(both);
  cv::Mat mask = cv::Mat::zeros(kSize, CV_8U);
  FillPolygon(mask, truth, 255);
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      if (mask.at<uint8_t>(y, x) == 0) continue;
      // Lambert shading of the normal at this x under a light 30 degrees off the view.
      const double t = std::clamp((x - top.cx) / top.a, -1.0, 1.0);
      const double lambert = std::max(0.0, std::cos(std::asin(t) - kPi / 6));
      img.at<uint8_t>(y, x) = static_cast<uint8_t>(shaded ? 30 + 70 * lambert : 80);
    }
  }
  FillPolygon(img, EllipsePoints(top), 230);
  return img;
}

TEST(Cylinders, StripCapOnAShadedBodyOnly) {
  std::vector<cv::Point2d> truth;
  const GivenEllipse shaded(DrawThinTopped(true, truth), kThinTop, true);
  EXPECT_GE(BestCylinderIoU(shaded.tree, truth), kMinIoU);
  const GivenEllipse flat(DrawThinTopped(false, truth), kThinTop, true);
  EXPECT_LT(BestCylinderIoU(flat.tree, truth, true), 0.5);
  // Without the shading tests the flat body makes a cylinder hypothesis (masked here, as
  // its place is a cube's).
  GestaltOptions lax;
  lax.cylinders.min_body_shading = 0;
  lax.cylinders.max_shading_along = 1e9;
  const GivenEllipse flat_lax(DrawThinTopped(false, truth), kThinTop, true, lax);
  EXPECT_GE(BestCylinderIoU(flat_lax.tree, truth, true), kMinIoU);
}

// The ellipses' verdicts (engine/ellipse_verdicts.h): the drum's silhouette is reported by
// the ellipse stage, but it is the cylinder's outline, not a cap; the same ellipse with no
// drum behind it stays reported.
TEST(EllipseVerdicts, DrumSilhouetteIsNoCap) {
  EllipseVerdicts v;
  const GivenSilhouette drum(DrawDrum(100));
  drum.tree.JudgeEllipses(v);
  ASSERT_EQ(v.verdict.size(), 1u);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kSilhouette);
  ASSERT_TRUE(v.by[0].valid());
  EXPECT_FALSE(drum.tree.cylinders().masked(v.by[0]));
  cv::Mat plain = FlatImage(kSize, 200);
  FillPolygon(plain, EllipsePoints(kDrumSilhouette), 80);
  GivenSilhouette(plain).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  EXPECT_FALSE(v.by[0].valid());
  GestaltOptions off;
  off.verdicts.silhouettes = false;
  GivenSilhouette(DrawDrum(100), off).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
}

// A strip is a cap candidate; a one-cap cylinder on a shaded body confirms it as a cap, a flat
// body (a box's thin top face) does not; an arcs' cap candidate needs a whole ellipse's support.
TEST(EllipseVerdicts, StripOnAShadedBodyIsACap) {
  EllipseVerdicts v;
  std::vector<cv::Point2d> truth;
  const GivenEllipse shaded(DrawThinTopped(true, truth), kThinTop, true);
  shaded.tree.JudgeEllipses(v);
  ASSERT_EQ(v.verdict.size(), 1u);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kConfirmedCap);
  ASSERT_TRUE(v.by[0].valid());
  EXPECT_EQ(shaded.tree.cylinders().kind(v.by[0]), CylinderKind::kOneCap);
  GivenEllipse(DrawThinTopped(false, truth), kThinTop, true).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kCandidate);
  GestaltOptions off;
  off.verdicts.strip_caps = false;
  GivenEllipse(DrawThinTopped(true, truth), kThinTop, true, off).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kCandidate);
  // The same cap as an arcs' cap candidate: confirmed when supported as a whole ellipse is.
  const ArcId arc[] = {ArcId(0)};
  GivenEllipse(DrawThinTopped(true, truth), kThinTop, true, {}, arc, 0.9f).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kConfirmedCap);
  GivenEllipse(DrawThinTopped(true, truth), kThinTop, true, {}, arc, 0.5f).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kCandidate);
}

// A ball lit from the upper left (Lambert) inside `disc`, on a floor of about its mean
// brightness (on a much brighter or darker one, the rim's step outweighs any shading).
cv::Mat DrawBall(const Ellipse& disc) {
  cv::Mat img = FlatImage(kSize, 120);
  const Vec2 light{-0.5, -0.3};
  const double lz = std::sqrt(1 - light.x * light.x - light.y * light.y);
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      const double nx = (x - disc.cx) / disc.a, ny = (y - disc.cy) / disc.b;
      const double r2 = nx * nx + ny * ny;
      if (r2 > 1) continue;
      const double lambert = std::max(0.0, nx * light.x + ny * light.y + std::sqrt(1 - r2) * lz);
      img.at<uint8_t>(y, x) = static_cast<uint8_t>(30 + 170 * lambert);
    }
  }
  return img;
}

// A ball's outline is an ellipse, but its interior is shaded like no flat circle's: it is not
// reported (unless a cylinder holds it). A flat disc, plain or checkered, is.
TEST(EllipseVerdicts, ShadedBallIsNoFlatCircle) {
  const Ellipse disc{160, 130, 40, 36, 0};
  EllipseVerdicts v;
  const GivenEllipse ball(DrawBall(disc), disc, false);
  ball.tree.JudgeEllipses(v);
  ASSERT_EQ(v.verdict.size(), 1u);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kShaded);
  EXPECT_GT(v.shading[0], 0.6f);
  cv::Mat plain = FlatImage(kSize, 200);
  FillPolygon(plain, EllipsePoints(disc), 90);
  GivenEllipse(plain, disc, false).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  EXPECT_GE(v.shading[0], 0.0f);
  EXPECT_LT(v.shading[0], 0.1f);
  // Print on a flat face has gradients every way; the fit's smooth part stays small.
  cv::Mat checkered = plain.clone();
  cv::Mat inside = cv::Mat::zeros(kSize, CV_8U);
  FillPolygon(inside, EllipsePoints(disc), 255);
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      if (inside.at<uint8_t>(y, x) != 0 && ((x / 6 + y / 6) % 2) != 0) {
        checkered.at<uint8_t>(y, x) = 130;
      }
    }
  }
  GivenEllipse(checkered, disc, false).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  EXPECT_LT(v.shading[0], 0.3f);
  GestaltOptions off;
  off.verdicts.max_interior_shading = kShadingOff;
  GivenEllipse(DrawBall(disc), disc, false, off).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  // Too thin to sample clear of the rim, or no gradient: not measured.
  EXPECT_EQ(InteriorShading(ball.low_level.edge_map(), Ellipse{160, 130, 40, 3, 0}), -1.0);
  EXPECT_EQ(InteriorShading(EdgeMapView{}, disc), -1.0);
}

// A stage ellipse flatter than 1 : 5 with rims under 8 px apart is reported only as a cap a
// one-cap cylinder confirms; a larger flat one, or any with the rule off, stays reported.
TEST(EllipseVerdicts, FlatEllipseNeedsACylinder) {
  EllipseVerdicts v;
  const Ellipse sliver{160, 130, 30, 3, 0.1};
  cv::Mat img = FlatImage(kSize, 200);
  FillPolygon(img, EllipsePoints(sliver), 90);
  GivenEllipse(img, sliver, false).tree.JudgeEllipses(v);
  ASSERT_EQ(v.verdict.size(), 1u);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kFlat);
  GestaltOptions off;
  off.verdicts.min_axis_ratio = 0;
  GivenEllipse(img, sliver, false, off).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  const Ellipse wide{160, 130, 60, 8, 0.1};
  cv::Mat wide_img = FlatImage(kSize, 200);
  FillPolygon(wide_img, EllipsePoints(wide), 90);
  GivenEllipse(wide_img, wide, false).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  // The thin top of a shaded body, as the stage's own ellipse: the cylinder confirms it, but
  // only if its body is shaded as a strip's must be (CylinderOptions::min_body_shading; the
  // cylinder itself stands either way on a stage ellipse).
  // (Fitted to arcs: without them a given ellipse is a strip, confirmed as strips are.)
  std::vector<cv::Point2d> truth;
  const ArcId arc[] = {ArcId(0)};
  GivenEllipse(DrawThinTopped(true, truth), kThinTop, false, {}, arc).tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kConfirmedCap);
  GestaltOptions unshaded;
  unshaded.cylinders.min_body_shading = 1e6;
  const GivenEllipse strict(DrawThinTopped(true, truth), kThinTop, false, unshaded, arc);
  EXPECT_GE(UnmaskedOfKind(strict.tree.cylinders(), CylinderKind::kOneCap), 1u);
  strict.tree.JudgeEllipses(v);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kFlat);
}

// The two edges of a thick rim, fitted as two ellipses that overlap by 0.76, are one
// ellipse found twice: the stronger is reported, the other is a duplicate of it. A concentric
// ellipse half the size (overlap 0.25) is another ellipse.
TEST(EllipseVerdicts, DuplicateIsReportedOnce) {
  const Ellipse outer{160, 130, 40, 30, 0.2}, inner{160, 130, 35, 26, 0.2};
  const Ellipse hole{160, 130, 20, 15, 0.2};
  ASSERT_NEAR(EllipseOverlap(outer, inner), 35.0 * 26 / (40 * 30), 2e-3);
  cv::Mat img = FlatImage(kSize, 200);
  FillPolygon(img, EllipsePoints(outer), 90);
  FillPolygon(img, EllipsePoints(inner), 150);
  FillPolygon(img, EllipsePoints(hole), 60);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  AddGaussianNoise(img, 2.0, 3);
  LowLevelFrame low_level;
  RunLowLevelSerial(ViewOfMat(img), LowLevelOptions{}, low_level);
  EllipseStore store;
  float score = 300;
  for (const Ellipse& e : {outer, inner, hole}) store.Append(e, 1.0f, 1.0f, score--, 0.3f, {});
  const auto judge = [&](GestaltOptions options) {
    options.verdicts.max_interior_shading = kShadingOff;  // the nested steps read as shading
    GestaltTree tree;
    tree.Prepare(low_level.lines(), low_level.segments(), low_level.summary(), options, &store,
                 low_level.edge_map());
    tree.Run(Budget::Cycles(kManyCycles));
    EllipseVerdicts v;
    tree.JudgeEllipses(v);
    return v;
  };
  EllipseVerdicts v = judge({});
  ASSERT_EQ(v.verdict.size(), 3u);
  EXPECT_EQ(v.verdict[0], EllipseVerdict::kReported);
  EXPECT_EQ(v.verdict[1], EllipseVerdict::kDuplicate);
  EXPECT_EQ(v.duplicate_of[1], 0u);
  EXPECT_EQ(v.verdict[2], EllipseVerdict::kReported);
  EXPECT_EQ(v.duplicate_of[2], EllipseVerdicts::kNone);
  GestaltOptions strict;  // the scorer's own 0.8: the two edges are two ellipses
  strict.verdicts.duplicate_overlap = 0.8;
  v = judge(strict);
  EXPECT_EQ(v.verdict[1], EllipseVerdict::kReported);
  GestaltOptions off;
  off.verdicts.duplicate_overlap = 2;
  v = judge(off);
  for (const EllipseVerdict e : v.verdict) EXPECT_EQ(e, EllipseVerdict::kReported);
}

// A standing cylinder seen from above: the stage reports its top cap, and proposes the bottom
// rim, whose far half the body hides, only as an arcs' cap candidate (supported along about
// half its perimeter). The two-cap cylinder on both confirms such a candidate when its edgels
// support it as the bound asks (a one-cap cylinder asks the same); the default bound, a whole
// ellipse's, leaves a half-hidden rim a candidate.
TEST(EllipseVerdicts, TwoCapCylinderConfirmsItsArcCap) {
  const Ellipse top{160, 70, 40, 18, 0}, bottom{160, 190, 40, 18, 0};
  std::vector<cv::Point2d> truth;
  const cv::Mat img = DrawCylinder(top, bottom, 90, 150, truth);
  struct Judged {
    EllipseVerdict top, rim;
    bool by_two_caps;  // the rim's verdict came from a two-cap cylinder
  };
  const auto judge = [&](double min_support, bool two_cap_caps) {
    GestaltOptions o;
    o.verdicts.min_arc_cap_support = min_support;
    o.verdicts.two_cap_caps = two_cap_caps;
    Frame f(img, o);
    f.tree.Run(Budget::Cycles(kManyCycles));
    const EllipseStore& es = f.low_level.ellipses();
    EXPECT_GE(es.Size(), 2u);
    if (es.Size() < 2) return Judged{};
    // Neither masked, so that store ids 0 and 1 are the grouper's (and the verdicts') 0 and 1.
    EXPECT_FALSE(es.masked_by(EllipseId(0)).valid());
    EXPECT_FALSE(es.masked_by(EllipseId(1)).valid());
    EXPECT_FALSE(es.cap_only(EllipseId(0)));
    EXPECT_TRUE(es.cap_only(EllipseId(1)));
    EXPECT_LT(Distance(Vec2{es.ellipse(EllipseId(1)).cx, es.ellipse(EllipseId(1)).cy},
                       Vec2{bottom.cx, bottom.cy}),
              1.0);
    EXPECT_NEAR(es.support(EllipseId(1)), 0.5, 0.1);
    EllipseVerdicts v;
    f.tree.JudgeEllipses(v);
    EXPECT_GE(v.verdict.size(), 2u);
    if (v.verdict.size() < 2) return Judged{};
    return Judged{v.verdict[0], v.verdict[1],
                  v.by[1].valid() && f.tree.cylinders().kind(v.by[1]) == CylinderKind::kTwoCaps};
  };
  const Judged lax = judge(0.45, true);
  EXPECT_EQ(lax.top, EllipseVerdict::kReported);
  EXPECT_EQ(lax.rim, EllipseVerdict::kConfirmedCap);
  EXPECT_TRUE(lax.by_two_caps);
  EXPECT_EQ(judge(0.45, false).rim, EllipseVerdict::kCandidate);  // no one-cap cylinder holds it
  EXPECT_EQ(judge(EllipseVerdictOptions{}.min_arc_cap_support, true).rim,
            EllipseVerdict::kCandidate);
}

TEST(EllipseVerdicts, OverlapOfFilledEllipses) {
  const Ellipse e{100, 80, 30, 12, 0.4};
  EXPECT_NEAR(EllipseOverlap(e, e), 1.0, 1e-9);
  // One inside the other: the ratio of the areas.
  EXPECT_NEAR(EllipseOverlap(Ellipse{0, 0, 10, 10, 0}, Ellipse{0, 0, 20, 20, 0}), 0.25, 1e-3);
  EXPECT_NEAR(EllipseOverlap(Ellipse{0, 0, 20, 10, 0}, Ellipse{0, 0, 20, 5, 0}), 0.5, 1e-3);
  EXPECT_EQ(EllipseOverlap(e, Ellipse{200, 80, 30, 12, 0.4}), 0.0);
  // Crossed at right angles: symmetric, and between the inner square's share and the areas'.
  const Ellipse turned{100, 80, 30, 12, 0.4 + kPi / 2};
  const double v = EllipseOverlap(e, turned);
  EXPECT_NEAR(v, EllipseOverlap(turned, e), 1e-9);
  EXPECT_GT(v, 0.2);
  EXPECT_LT(v, 0.5);
}

TEST(Cylinders, EllipseAloneIsNoCylinder) {
  cv::Mat img = FlatImage(kSize, 200);
  FillPolygon(img, EllipsePoints(Ellipse{160, 130, 60, 30, 0.3}), 80);
  Frame f(img);
  ASSERT_GE(f.low_level.ellipses().Size(), 1u);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_EQ(f.tree.cylinders().Size(), 0u);
  EXPECT_EQ(f.tree.cones().Size(), 0u);
  EXPECT_EQ(UnmaskedCubes(f.tree), 0u);  // nor a box, however its outline is cut into lines
}

// A cone seen from above its base: the apex and the front half of the base rim.
TEST(Cones, DrawnConeHasItsOutline) {
  cv::Mat img = FlatImage(kSize, 200);
  std::vector<cv::Point2d> pts = EllipsePoints(Ellipse{160, 200, 36, 9, 0});
  pts.push_back({160, 40});
  const std::vector<cv::Point2d> truth = Hull(pts);
  FillPolygon(img, truth, 70);
  Frame f(img);
  f.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GE(f.tree.grouper().apexes().Size(), 1u);
  EXPECT_GE(BestConeIoU(f.tree, truth), kMinIoU);
  EXPECT_EQ(Unmasked(f.tree.cylinders()), 0u);
}

// Same image, seed and cycles: the same cylinders and cones; more cycles keep them.
TEST(CurvedShapes, DeterministicAndMonotone) {
  const Ellipse top{160, 70, 40, 18, 0}, bottom{160, 190, 40, 18, 0};
  std::vector<cv::Point2d> truth;
  const cv::Mat img = DrawCylinder(top, bottom, 90, 150, truth);
  Frame a(img, 7), b(img, 7);
  a.tree.Run(Budget::Cycles(3000));
  b.tree.Run(Budget::Cycles(3000));
  ASSERT_EQ(a.tree.cylinders().Size(), b.tree.cylinders().Size());
  for (uint32_t i = 0; i < a.tree.cylinders().Size(); ++i) {
    const CylinderId id(i);
    EXPECT_EQ(a.tree.cylinders().sig(id), b.tree.cylinders().sig(id));
    EXPECT_EQ(a.tree.cylinders().cap(id, 1).cx, b.tree.cylinders().cap(id, 1).cx);
  }
  ASSERT_EQ(a.tree.grouper().e_junctions().Size(), b.tree.grouper().e_junctions().Size());
  const uint32_t before = a.tree.cylinders().Size();
  a.tree.Run(Budget::Cycles(kManyCycles));
  EXPECT_GE(a.tree.cylinders().Size(), before);
  EXPECT_GE(BestCylinderIoU(a.tree, truth), kMinIoU);
}

TEST(CurvedShapes, StoreColumnsStayEqual) {
  const Ellipse top{160, 70, 40, 18, 0}, bottom{160, 190, 40, 18, 0};
  std::vector<cv::Point2d> truth;
  Frame f(DrawCylinder(top, bottom, 90, 150, truth));
  f.tree.Run(Budget::Cycles(kManyCycles));
  for (const auto& sizes : {f.tree.cylinders().ColumnSizes(), f.tree.cones().ColumnSizes(),
                            f.tree.grouper().e_junctions().ColumnSizes()}) {
    for (const std::size_t n : sizes) EXPECT_EQ(n, sizes.front());
  }
}

}  // namespace
}  // namespace gestalt
