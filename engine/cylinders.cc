#include "engine/cylinders.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "kernels/check.h"
#include "kernels/fast_math.h"

namespace gestalt {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = kPi / 2;
// Way 2's far-rim search: positions along the sides (at most this many) and perspective
// scales of the far cap against the near one (the rendered scenes' far caps are 0.75-1.0
// of the near ones).
constexpr double kFarRimSteps = 48;
constexpr double kFarRimScales[] = {1.0, 0.85, 0.7};
constexpr int kFarRimPoints = 192;  // samples of the half rim at most (a rim of 380 px)
// Way 2: far-rim samples within kBorder px of the image's border are not tested (the edge
// detector's 3 x 3 gradient leaves the outermost pixels without edgels), and at least
// kMinFarRimInside of them must lie inside: a rim mostly beyond the border is a guess.
constexpr double kBorder = 1.0;
constexpr double kMinFarRimInside = 0.25;
// Body shading (CylinderOptions::min_body_shading): cross lines at these fractions of the way
// from the near cap's centre to the far one's (the cap's own face and the far rim's shadow
// left out), over this fraction of the cap's semi-major axis either side of the axis (the
// silhouette's edgels and their 2 px gradient support left out for caps of a >= 6 px).
constexpr double kShadingStations[] = {0.25, 0.4, 0.55, 0.7};
constexpr double kShadingWidth = 0.6;
// Way 3: the near cap's inner rim is sampled over its half's middle, this far (rad) from each
// vertex: near the vertices it runs within a pixel of the silhouette, whose edgels would
// count for it (at 30 degrees from a vertex of a cap with B / A = 0.8 it is 1.3 px inside
// for A = 12 px, the rendered drums' caps).
constexpr double kInnerRimMargin = kPi / 6;
// Way 3: the caps' B / A tried, cos of the angle between the line of sight and the axis,
// from kMinSilhouetteRatio to 1 in steps of kInnerRimStep px of B or of 0.1 of A, whichever is
// finer. The rim's middle lies at S.a - 2 B from S's centre (the cap's centre at S.a - B, the
// rim B beyond it), so it moves 2 px per px of B; EdgeNear's window reaches 1 px, and at half
// a pixel of B some B puts the rim within half a pixel of where it is. Below 0.3 the caps are
// flat and the cylinder is long, where S is no longer an ellipse.
constexpr double kMinSilhouetteRatio = 0.3;
constexpr double kInnerRimStep = 0.5;
constexpr int kInnerRimPoints = 96;  // samples of the inner rim at most
// Way 3: a rim sample counts only this far (px) inside S (EdgeNear looks 1 px around, and
// S's edgels spread 0.5 px), and at least kMinInnerRimSamples must: smaller silhouettes
// hold no inner rim that their own outline would not cover.
constexpr double kInnerRimClearance = 2.0;
constexpr int kMinInnerRimSamples = 8;
// Way 3: the control rims lie this far (px) off the rim along its normal: outside EdgeNear's
// 3 x 3 window (1.5 px at most) of a rim sample within 1 px of the true rim.
constexpr double kInnerRimControl = 3.5;
// Way 3: the near cap's face is tested inside its outline (16 points) shrunk to 0.7 of its
// size about its centre, clear of the rim's edgels and their 1 px spread for caps of A >= 5 px.
constexpr int kCapFacePoints = 16;
constexpr double kCapFaceShrink = 0.7;
// Ways 4 and 5: rims of caps under 5 px (semi-major) hold no inner rim kInnerRimClearance
// inside S over kMinInnerRimSamples.
constexpr double kMinRimRadius = 5.0;
// Ways 4 and 5 are for sides too short for lines; caps over this radius have sides of at
// least 20 px at the smallest side ratio (min_side_ratio 0.2 of the diameter), twice the
// lines' 10 px minimum: ways 1 and 2 find them (and one such silhouette costs up to 1 ms).
constexpr double kMaxRimRadius = 50.0;
// Ways 4 and 5: sides over this many caps' diameters are long enough for lines
// (LineOptions' 10 px minimum at the rendered drums' 12 px caps is 0.4 diameters; the drum's
// own sides reach 0.7 of it where it is seen whole).
constexpr double kMaxRimSideRatio = 1.0;
// Way 4: a circle's arc is a cap's rim only when the cap is nearly round, B / A of 0.7 or
// more (a flatter half ellipse breaks into short arcs of other radii); the caps' B / A tried
// start here (instead of kMinSilhouetteRatio).
constexpr double kMinRimCapRatio = 0.7;
// Way 5: the sides are followed from the near cap's vertices one pixel at a time, across gaps
// of at most kMaxSideGap px; the axis is tried in steps of kAxisStep (rad, 5 degrees: a side of
// 2 A = 24 px moves 2 px at its end). The sides reach at least kMinNearRimSides of A: the near
// cap's inner rim leaves the side lines by under 1 px (EdgeNear's window) over the first
// 0.3 A for the caps' B / A of 0.7 or more, so shorter sides may be the rim itself.
constexpr int kMaxSideGap = 2;
constexpr double kAxisStep = 0.08726646259971647;
constexpr double kMinNearRimSides = 0.5;
// Ways 3-5, the body (tested for ways 4 and 5): pixels of S at least this far (px) inside it and as
// far outside the near cap (its face and inner rim), so that neither the outline's nor the rim's
// edgels and their 1 px spread count; with fewer than kMinBodyPixels such pixels the body is too
// thin to test.
constexpr double kBodyClearance = 2.0;
constexpr int kMinBodyPixels = 10;
constexpr double kBodyGrid = 48;  // rows and columns of the body's samples at most

// Distance of p inside the ellipse e from its boundary, approximated by the radial distance
// (exact on a circle; within 1 px for the caps' ratios here): > 0 inside.
double SilhouetteGap(const Ellipse& e, Vec2 p) {
  const Vec2 u = EllipseAxis(e), n{-u.y, u.x};
  const Vec2 d = p - Vec2{e.cx, e.cy};
  const double x = Dot(d, u), y = Dot(d, n);
  const double r = Hypot(x, y);
  if (r <= 0) return e.b;
  const double q = std::sqrt((x * x) / (e.a * e.a) + (y * y) / (e.b * e.b));  // 1 on S
  return r * (1 / q - 1);
}

// Mean |gradient| across an axis (along `across`) and along it (the normal of `across`) over
// the pixels added, edge pixels left out: the shading measure of BodyShading and
// SilhouetteBody.
struct GradientSums {
  double across = 0, along = 0;
  int count = 0;
  void Add(const EdgeMapView& g, std::size_t i, Vec2 dir) {
    if (g.state[i] == kEdgePixelState) return;
    across += std::abs(g.gx[i] * dir.x + g.gy[i] * dir.y);
    along += std::abs(g.gx[i] * -dir.y + g.gy[i] * dir.x);
    ++count;
  }
  // {across, along}, {-1, -1} without pixels.
  std::pair<double, double> Means() const {
    if (count == 0) return {-1, -1};
    return {across / count, along / count};
  }
};

// The body of a silhouette S (see kBodyClearance): inside S, outside the near cap. Its
// edgels per pixel, and over its other pixels the mean |gradient| across the axis (along
// `across`, the caps' major axis) and along it (as BodyShading); each -1 when too few pixels
// are left (the gradient's without one).
struct Body {
  double edges = -1, across = -1, along = -1;
};
Body SilhouetteBody(const uint8_t* edges, int width, int height, const EdgeMapView& g,
                    const Ellipse& s, const Ellipse& near, Vec2 across) {
  const long x0 = std::max(0L, RoundToPixel(s.cx - s.a)),
             x1 = std::min(static_cast<long>(width) - 1, RoundToPixel(s.cx + s.a));
  const long y0 = std::max(0L, RoundToPixel(s.cy - s.a)),
             y1 = std::min(static_cast<long>(height) - 1, RoundToPixel(s.cy + s.a));
  // A large S is sampled on a coarser grid: kBodyGrid rows and columns at most.
  const long stride = std::max(1L, static_cast<long>(std::ceil(2 * s.a / kBodyGrid)));
  int count = 0, hit = 0;
  GradientSums shading;
  for (long y = y0; y <= y1; y += stride) {
    for (long x = x0; x <= x1; x += stride) {
      const Vec2 p{static_cast<double>(x), static_cast<double>(y)};
      if (SilhouetteGap(s, p) < kBodyClearance || SilhouetteGap(near, p) > -kBodyClearance) {
        continue;
      }
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(x);
      ++count;
      hit += edges[i] != 0 ? 1 : 0;
      if (g.gx == nullptr || g.width != width) continue;
      shading.Add(g, i, across);
    }
  }
  Body b;
  if (count < kMinBodyPixels) return b;
  b.edges = static_cast<double>(hit) / count;
  const auto [mean_across, mean_along] = shading.Means();
  b.across = mean_across;
  b.along = mean_along;
  return b;
}

// Ways 4 and 5: the silhouette S from its two outermost points along the axis, as wide as
// the caps' semi-major axis.
Ellipse SilhouetteThrough(Vec2 from, Vec2 to, double width) {
  const Vec2 m = (from + to) * 0.5, d = to - from;
  Ellipse s;
  s.cx = m.x;
  s.cy = m.y;
  s.a = Norm(d) / 2;
  s.b = width;
  s.angle = std::atan2(d.y, d.x);
  if (s.angle < 0) s.angle += kPi;
  if (s.angle >= kPi) s.angle -= kPi;
  return s;
}

// Angle between the directions of a and b, in [0, pi] (directed).
double DirectedAngle(Vec2 a, Vec2 b) {
  const double c = Dot(Normalized(a), Normalized(b));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Edgels per pixel inside the hull of both caps (16 points each; no allocation).
double Interior(const uint8_t* edges, int width, int height, const Ellipse& a, const Ellipse& b,
                double shrink) {
  constexpr int kPoints = 16;
  std::array<Vec2, 2 * kPoints> p;
  for (int i = 0; i < kPoints; ++i) {
    p[i] = EllipsePoint(a, kCurveTwoPi * i / kPoints);
    p[kPoints + i] = EllipsePoint(b, kCurveTwoPi * i / kPoints);
  }
  std::array<Vec2, 4 * kPoints> h;
  const std::size_t n = ConvexHullInto(p, h);
  return InteriorEdgeFraction(edges, width, height, std::span<const Vec2>(h.data(), n), shrink);
}

// The body's shading (engine/ellipses.h EdgeMapView units: 128 per grey level per pixel of a
// ramp): the mean |gradient| across the axis (along u) and along it, over the body, on cross
// lines at kShadingStations of the way from `near` to `far`, each over the middle
// kShadingWidth of the caps' width, edge pixels left out. A curved body shades across its
// axis and, a ruled surface, not along it; a box's flat face is evenly lit (noise only, the
// same both ways) and texture has gradients both ways. {-1, -1} without a gradient or samples.
struct Shading {
  double across = -1, along = -1;
};
Shading BodyShading(const EdgeMapView& g, const Ellipse& near, const Ellipse& far, Vec2 u) {
  if (g.gx == nullptr) return {};
  const Vec2 cn{near.cx, near.cy}, cf{far.cx, far.cy};
  GradientSums sums;
  for (const double f : kShadingStations) {
    const Vec2 m = cn + (cf - cn) * f;
    const double half = kShadingWidth * near.a;
    for (double x = -half; x <= half; x += 1.0) {
      const Vec2 p = m + u * x;
      const long px = RoundToPixel(p.x), py = RoundToPixel(p.y);
      if (px < 0 || py < 0 || px >= g.width || py >= g.height) continue;
      const std::size_t i = static_cast<std::size_t>(py) * static_cast<std::size_t>(g.width) +
                            static_cast<std::size_t>(px);
      sums.Add(g, i, u);
    }
  }
  const auto [across, along] = sums.Means();
  return {across, along};
}

// Does a cylinder on the registered ellipse e pass the shading tests (CylinderOptions::
// min_body_shading, max_shading_along) with the body's shading s?
bool ShadedEnough(const LineGrouper& g, uint32_t e, const Shading& s, const CylinderOptions& o) {
  if (s.across < 0) return true;  // not measured (no gradient)
  if (g.ellipse_cap_only(e) && s.across < o.min_body_shading) return false;
  return !(g.ellipse_strip(e) && s.along > o.max_shading_along * s.across);
}

}  // namespace

Status CylinderOptions::Validate() const {
  const double kHuge = 1e9;
  for (const Status& s : {
           InRange("cylinders.max_angle", max_angle, 0, kHalfPi),
           InRange("cylinders.min_side_ratio", min_side_ratio, 0, kHuge),
           InRange("cylinders.max_side_ratio", max_side_ratio, 0, kHuge),
           InRange("cylinders.min_side_balance", min_side_balance, 0, 1),
           InRange("cylinders.min_far_cap_ratio", min_far_cap_ratio, 0, kHuge),
           InRange("cylinders.min_far_support", min_far_support, 0, 1),
           InRange("cylinders.max_one_cap_geometry", max_one_cap_geometry, 0, kHuge),
           InRange("cylinders.min_polarity", min_polarity, 0, 1),
           InRange("cylinders.min_body_shading", min_body_shading, 0, kHuge),
           InRange("cylinders.max_shading_along", max_shading_along, 0, kHuge),
           InRange("cylinders.mask_overlap", mask_overlap, 0, 1),
           InRange("cylinders.max_interior_edges", max_interior_edges, 0, 1),
           InRange("cylinders.interior_shrink", interior_shrink, 0.05, 1),
           InRange("cylinders.min_inner_support", min_inner_support, 0, 1),
           InRange("cylinders.min_inner_contrast", min_inner_contrast, -1, 1),
           InRange("cylinders.min_silhouette_roundness", min_silhouette_roundness, 0, 1),
           InRange("cylinders.max_silhouette_roundness", max_silhouette_roundness, 0, 1),
           InRange("cylinders.max_cap_face_edges", max_cap_face_edges, 0, 1),
           InRange("cylinders.min_near_rim_radius", min_near_rim_radius, 0, kHuge),
           InRange("cylinders.min_rim_span", min_rim_span, 0, kPi),
           InRange("cylinders.min_near_rim_span", min_near_rim_span, 0, 2 * kPi),
           InRange("cylinders.min_rim_radius_ratio", min_rim_radius_ratio, 0, 1),
           InRange("cylinders.max_rim_axis_angle", max_rim_axis_angle, 0, kHalfPi),
           InRange("cylinders.max_rims_body_edges", max_rims_body_edges, 0, 1),
           InRange("cylinders.max_rims_body_along", max_rims_body_along, 0, kHuge),
       }) {
    if (!s.ok()) return s;
  }
  if (min_side_ratio > max_side_ratio) {
    return InvalidArgument("cylinders.min_side_ratio exceeds cylinders.max_side_ratio");
  }
  if (min_silhouette_roundness > max_silhouette_roundness) {
    return InvalidArgument(
        "cylinders.min_silhouette_roundness exceeds cylinders.max_silhouette_roundness");
  }
  return Status::Ok();
}

const char* CylinderKindName(CylinderKind kind) {
  switch (kind) {
    case CylinderKind::kTwoCaps:
      return "two_caps";
    case CylinderKind::kOneCap:
      return "one_cap";
    case CylinderKind::kSilhouette:
      return "silhouette";
    case CylinderKind::kRims:
      return "rims";
    case CylinderKind::kNearRim:
      return "near_rim";
  }
  return "?";
}

void CylinderStore::Clear() {
  kind_.clear();
  for (int k = 0; k < 2; ++k) {
    cap_[k].clear();
    ellipse_[k].clear();
    side_[k].clear();
    arc_[k].clear();
  }
  geometry_.clear();
  far_support_.clear();
  interior_.clear();
  polarity_.clear();
  shading_.clear();
  body_edges_.clear();
  sig_.clear();
  masked_by_.clear();
  claimed_by_cube_.clear();
}

void CylinderStore::Reserve(std::size_t n) {
  kind_.reserve(n);
  for (int k = 0; k < 2; ++k) {
    cap_[k].reserve(n);
    ellipse_[k].reserve(n);
    side_[k].reserve(n);
    arc_[k].reserve(n);
  }
  geometry_.reserve(n);
  far_support_.reserve(n);
  interior_.reserve(n);
  polarity_.reserve(n);
  shading_.reserve(n);
  body_edges_.reserve(n);
  sig_.reserve(n);
  masked_by_.reserve(n);
  claimed_by_cube_.reserve(n);
}

CylinderId CylinderStore::Append(CylinderKind kind, const Ellipse& cap0, const Ellipse& cap1,
                                 uint32_t ellipse0, uint32_t ellipse1, uint32_t side0,
                                 uint32_t side1, float geometry, float far_support, float sig) {
  const CylinderId id(Size());
  kind_.push_back(kind);
  cap_[0].push_back(cap0);
  cap_[1].push_back(cap1);
  ellipse_[0].push_back(ellipse0);
  ellipse_[1].push_back(ellipse1);
  side_[0].push_back(side0);
  side_[1].push_back(side1);
  arc_[0].push_back(CylinderId::kInvalid);
  arc_[1].push_back(CylinderId::kInvalid);
  geometry_.push_back(geometry);
  far_support_.push_back(far_support);
  interior_.push_back(0.0f);
  polarity_.push_back(1.0f);
  shading_.push_back(-1.0f);
  body_edges_.push_back(-1.0f);
  sig_.push_back(sig);
  masked_by_.push_back(CylinderId());
  claimed_by_cube_.push_back(CylinderId::kInvalid);
  return id;
}

std::size_t CylinderStore::OutlineInto(CylinderId c, std::span<Vec2> points,
                                       std::span<Vec2> hull) const {
  GESTALT_CHECK(points.size() >= 2 * kOutlinePoints && hull.size() >= 4 * kOutlinePoints);
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < kOutlinePoints; ++i) {
      points[static_cast<std::size_t>(k * kOutlinePoints + i)] =
          EllipsePoint(cap(c, k), kCurveTwoPi * i / kOutlinePoints);
    }
  }
  return ConvexHullInto(points.first(2 * kOutlinePoints), hull);
}

std::vector<Vec2> CylinderStore::Outline(CylinderId c) const {
  std::array<Vec2, 2 * kOutlinePoints> points;
  std::vector<Vec2> hull(4 * kOutlinePoints);
  hull.resize(OutlineInto(c, points, hull));
  return hull;
}

std::vector<std::size_t> CylinderStore::ColumnSizes() const {
  return {kind_.size(),       cap_[0].size(),         cap_[1].size(),      ellipse_[0].size(),
          ellipse_[1].size(), side_[0].size(),        side_[1].size(),     arc_[0].size(),
          arc_[1].size(),     geometry_.size(),       far_support_.size(), interior_.size(),
          polarity_.size(),   shading_.size(),        body_edges_.size(),  sig_.size(),
          masked_by_.size(),  claimed_by_cube_.size()};
}

void CylinderFormer::Prepare(const CylinderOptions& options, const uint8_t* edges, int width,
                             int height, const EdgeMapView& gradient) {
  options_ = options;
  gradient_ = gradient;
  edges_ = edges;
  width_ = width;
  height_ = height;
  store_.Clear();
  tried_.Clear();
  // Room for NearMap() at the first frame of this size, as for the tree's own edge map.
  const std::size_t pixels =
      static_cast<std::size_t>(std::max(0, width)) * static_cast<std::size_t>(std::max(0, height));
  near_.reserve(pixels);
  near_ready_ = false;
}

const uint8_t* CylinderFormer::NearMap() {
  if (near_ready_) return near_.data();
  const std::size_t w = static_cast<std::size_t>(std::max(0, width_));
  const std::size_t h = static_cast<std::size_t>(std::max(0, height_));
  near_.resize(w * h);
  // Separable: the vertical 3-maximum of the edge map, then the horizontal one in place
  // (carrying the left neighbour's value from before its own update).
  for (std::size_t y = 0; y < h; ++y) {
    const uint8_t* mid = edges_ + y * w;
    const uint8_t* up = y > 0 ? mid - w : mid;
    const uint8_t* down = y + 1 < h ? mid + w : mid;
    uint8_t* out = near_.data() + y * w;
    for (std::size_t x = 0; x < w; ++x) {
      out[x] = (up[x] | mid[x] | down[x]) != 0 ? 1 : 0;
    }
    uint8_t left = 0;
    for (std::size_t x = 0; x < w; ++x) {
      const uint8_t here = out[x];
      out[x] = static_cast<uint8_t>(left | here | (x + 1 < w ? out[x + 1] : 0));
      left = here;
    }
  }
  near_ready_ = true;
  return near_.data();
}

void CylinderFormer::Reserve(uint32_t cylinders, uint32_t keys, uint32_t rim_arcs) {
  rim_arcs_.reserve(rim_arcs);
  store_.Reserve(cylinders);
  order_.reserve(cylinders);
  tried_.Reserve(keys);
}

double CylinderFormer::Geometry(const std::array<Vec2, 2>& va, const std::array<Vec2, 2>& vb,
                                Vec2 axis_a, Vec2 axis_b, double a_a, double a_b) const {
  const Vec2 s0 = vb[0] - va[0], s1 = vb[1] - va[1];
  const double l0 = Norm(s0), l1 = Norm(s1);
  if (l0 < 1 || l1 < 1) return -1;
  for (const double l : {l0, l1}) {
    for (const double a : {a_a, a_b}) {
      const double r = l / (2 * a);
      if (r < options_.min_side_ratio || r > options_.max_side_ratio) return -1;
    }
  }
  double angles[6];
  angles[0] = UndirectedAngle(axis_a, axis_b);  // alpha
  angles[1] = DirectedAngle(s0, s1);            // beta: both sides run the same way
  int k = 2;
  for (const Vec2 axis : {axis_a, axis_b}) {
    for (const Vec2 s : {s0, s1}) angles[k++] = kHalfPi - UndirectedAngle(axis, s);  // gamma
  }
  double sum = 0;
  for (const double x : angles) {
    if (x > options_.max_angle) return -1;
    sum += x;
  }
  return sum;
}

bool CylinderFormer::Known(uint32_t e0, uint32_t e1, uint32_t s0, uint32_t s1, Vec2 far) const {
  for (uint32_t c = 0; c < store_.Size(); ++c) {
    const CylinderId id(c);
    const uint32_t f0 = store_.ellipse(id, 0), f1 = store_.ellipse(id, 1);
    if (e1 != CylinderId::kInvalid) {
      // Two caps: one cylinder per pair of ellipses (the reference adds shared lines to it).
      if ((f0 == e0 && f1 == e1) || (f0 == e1 && f1 == e0)) return true;
    } else if (f0 == e0 && f1 == CylinderId::kInvalid) {
      const uint32_t t0 = store_.side(id, 0), t1 = store_.side(id, 1);
      const Ellipse& cap = store_.cap(id, 1);
      // The same sides reaching as far (a longer chain since makes a new hypothesis).
      if (((t0 == s0 && t1 == s1) || (t0 == s1 && t1 == s0)) &&
          Distance(Vec2{cap.cx, cap.cy}, far) < 0.5) {
        return true;
      }
    }
  }
  return false;
}

void CylinderFormer::OnEJunction(const LineGrouper& g, EJunctionId j,
                                 std::vector<CylinderId>& out) {
  out.clear();
  Consider(g, j, out);
  if (!out.empty()) Mask();
}

void CylinderFormer::OnCollinearity(const LineGrouper& g, CollinearityId c,
                                    std::vector<CylinderId>& out) {
  out.clear();
  const EJunctionStore& ej = g.e_junctions();
  if (ej.Size() == 0) return;
  const CollinearityStore& coll = g.collinearities();
  const LineEndLinks& links = g.links();
  for (int k = 0; k < 2; ++k) {
    // Walk back from the junction along the chain through it: every line on the way whose
    // E-junction is at its end away from the junction has a side chain that just grew.
    uint32_t piece = coll.line(c, k).value;
    int toward = coll.end(c, k);  // the piece's end that faces the new collinearity
    for (int step = 0; step < kMaxChainLines; ++step) {
      const uint32_t original = g.original(LineId(piece)).value;
      for (EJunctionId j = ej.first_of_line(original); j.valid(); j = ej.next_of_line(j)) {
        if (ej.end(j) == 1 - toward) Consider(g, j, out);
      }
      uint32_t next = LineEndLinks::kNone;
      int next_toward = 0;
      for (uint32_t i = links.head(piece, 1 - toward); i != LineEndLinks::kNone;
           i = links.link(i).next) {
        const auto& l = links.link(i);
        if (l.type != JunctionType::kCollinearity) continue;
        next = l.partner;
        next_toward = l.partner_end;
        break;
      }
      if (next == LineEndLinks::kNone) break;
      piece = next;
      toward = 1 - next_toward;
    }
  }
  if (!out.empty()) Mask();
}

void CylinderFormer::Consider(const LineGrouper& g, EJunctionId j, std::vector<CylinderId>& out) {
  const EJunctionStore& ej = g.e_junctions();
  const uint32_t e = ej.ellipse(j);
  // Way 1: an E-junction of another ellipse at the far end of this one's side chain (on the
  // chain's last line, or on this line itself).
  const ChainEnd far = ChainFar(g, ej.line(j), ej.end(j));
  const uint32_t far_line = g.original(LineId(far.piece)).value;
  for (const uint32_t line : {ej.line(j), far_line}) {
    const int want_end = line == ej.line(j) ? 1 - ej.end(j) : far.end;
    for (EJunctionId k = ej.first_of_line(line); k.valid(); k = ej.next_of_line(k)) {
      if (ej.ellipse(k) != e && ej.end(k) == want_end) TryTwoCaps(g, j, k, out);
    }
    if (far_line == ej.line(j)) break;
  }
  // Way 2: a side at the other vertex of the same ellipse.
  if (options_.one_cap) {
    for (EJunctionId k = ej.first_of_ellipse(e); k.valid(); k = ej.next_of_ellipse(k)) {
      if (k != j && ej.vertex(k) != ej.vertex(j) && ej.line(k) != ej.line(j)) {
        TryOneCap(g, j, k, out);
      }
    }
  }
}

void CylinderFormer::TryTwoCaps(const LineGrouper& g, EJunctionId a, EJunctionId b,
                                std::vector<CylinderId>& out) {
  const EJunctionStore& ej = g.e_junctions();
  const uint32_t ea = ej.ellipse(a), eb = ej.ellipse(b);
  if (Known(ea, eb, 0, 0, Vec2{})) return;
  const Ellipse& ca = g.ellipse(ea);
  const Ellipse& cb = g.ellipse(eb);
  // The shared line joins vertex(a) of ea to vertex(b) of eb; the other vertices match too.
  const int va = ej.vertex(a), vb = ej.vertex(b);
  const std::array<Vec2, 2> pa = {EllipseVertex(ca, va), EllipseVertex(ca, 1 - va)};
  const std::array<Vec2, 2> pb = {EllipseVertex(cb, vb), EllipseVertex(cb, 1 - vb)};
  const double geometry = Geometry(pa, pb, EllipseAxis(ca), EllipseAxis(cb), ca.a, cb.a);
  if (geometry < 0) return;
  // A strip cap needs a shaded body, as in way 2 (asked of strips only: on the cap candidates
  // of arcs, two caps are evidence enough -- the test cost 2 of playground's 34 cylinders and
  // 1 of clutter's 31; docs/RESULTS.md).
  if (g.ellipse_strip(ea) || g.ellipse_strip(eb)) {
    const Shading shading = BodyShading(gradient_, ca, cb, EllipseAxis(ca));
    if (!ShadedEnough(g, ea, shading, options_) || !ShadedEnough(g, eb, shading, options_)) {
      return;
    }
  }
  // Measured only when asked for: the hull can hold 10^5 pixels.
  const double interior = options_.max_interior_edges < 1
                              ? Interior(edges_, width_, height_, ca, cb, options_.interior_shrink)
                              : -1.0;
  if (interior > options_.max_interior_edges) return;
  const double sides = Distance(pa[0], pb[0]) + Distance(pa[1], pb[1]);
  const double evidence = g.ellipse_score(ea) + g.ellipse_score(eb) + sides;
  const double sig = evidence * (1 - geometry / (6 * options_.max_angle));
  const CylinderId id =
      store_.Append(CylinderKind::kTwoCaps, ca, cb, ea, eb, ej.line(a), CylinderId::kInvalid,
                    static_cast<float>(geometry), 1.0f, static_cast<float>(sig));
  store_.set_interior(id, static_cast<float>(interior));
  out.push_back(id);
}

void CylinderFormer::TryOneCap(const LineGrouper& g, EJunctionId a, EJunctionId b,
                               std::vector<CylinderId>& out) {
  const EJunctionStore& ej = g.e_junctions();
  const ChainEnd fa = ChainFar(g, ej.line(a), ej.end(a)), fb = ChainFar(g, ej.line(b), ej.end(b));
  {
    // Each pair of E-junctions is tried once per pair of side-chain ends (a new collinearity
    // that lengthens a chain makes a new try).
    const uint32_t lo = std::min(a.value, b.value), hi = std::max(a.value, b.value);
    const uint32_t plo = a.value < b.value ? fa.piece : fb.piece;
    const uint32_t phi = a.value < b.value ? fb.piece : fa.piece;
    const uint64_t key = (static_cast<uint64_t>(lo) << 44) ^ (static_cast<uint64_t>(hi) << 24) ^
                         (static_cast<uint64_t>(plo) << 12) ^ static_cast<uint64_t>(phi) ^
                         (static_cast<uint64_t>(phi) << 56);
    if (!tried_.Insert(key)) return;
  }
  const uint32_t e = ej.ellipse(a);
  const Ellipse& cap = g.ellipse(e);
  // Side k runs from vertex k to the far end of its chain.
  EJunctionId at[2] = {a, b};
  std::array<Vec2, 2> f = {fa.point, fb.point};
  if (ej.vertex(a) != 0) {
    std::swap(at[0], at[1]);
    std::swap(f[0], f[1]);
  }
  const std::array<Vec2, 2> v = {EllipseVertex(cap, 0), EllipseVertex(cap, 1)};
  const Vec2 s0 = f[0] - v[0], s1 = f[1] - v[1];
  const double l0 = Norm(s0), l1 = Norm(s1);
  if (std::min(l0, l1) < options_.min_side_balance * std::max(l0, l1)) return;
  if (Distance(f[0], f[1]) < options_.min_far_cap_ratio * 2 * cap.a) return;
  // Both sides must run the same way and square to the axis (checked on the sides as found),
  // then the far cap is the near one moved along the longer side.
  const Vec2 axis = EllipseAxis(cap);
  if (DirectedAngle(s0, s1) > options_.max_angle) return;
  const Vec2 d = l0 >= l1 ? s0 : s1;
  const std::array<Vec2, 2> vf = {v[0] + d, v[1] + d};
  double geometry = Geometry(v, vf, axis, axis, cap.a, cap.a);
  if (geometry < 0) return;
  for (const Vec2 s : {s0, s1}) {
    const double gamma = kHalfPi - UndirectedAngle(axis, s);
    if (gamma > options_.max_angle) return;
  }
  geometry += DirectedAngle(s0, s1);
  if (geometry > options_.max_one_cap_geometry) return;
  // The far rim: the near cap moved along the sides and shrunk by perspective, where its
  // half facing away is best covered by edgels. The side chains only bound the search: they
  // run past the rim where another edge continues them, and a cylinder's silhouette touches
  // the far rim beyond its vertices.
  const Vec2 dir = Normalized(d);
  const double longest = std::max(l0, l1);
  const double t_min = options_.min_side_ratio * 2 * cap.a;
  const double step = std::max(1.0, longest / kFarRimSteps);
  Ellipse far = cap;
  double support = -1;
  const uint8_t* near = NearMap();
  const std::size_t row = static_cast<std::size_t>(width_);
  std::array<Vec2, kFarRimPoints> half;  // the rim's half facing `dir`, about its centre
  for (const double scale : kFarRimScales) {
    Ellipse c = cap;
    c.cx = c.cy = 0;
    c.a *= scale;
    c.b *= scale;
    const double perimeter = 2 * kPi * std::sqrt((c.a * c.a + c.b * c.b) / 2);
    const int n = std::clamp(static_cast<int>(perimeter), 16, 2 * kFarRimPoints);
    int m = 0;
    for (int k = 0; k < n && m < kFarRimPoints; ++k) {
      const Vec2 p = EllipsePoint(c, 2 * kPi * k / n);
      if (Dot(p, dir) > 0) half[m++] = p;
    }
    if (m == 0) continue;
    for (double t = t_min; t <= longest + step; t += step) {
      const Vec2 centre = Vec2{cap.cx, cap.cy} + dir * t;
      // Samples beyond the image's border are unknown, not missing: a standing cylinder
      // close to the camera runs out of the frame at the bottom.
      int hit = 0, inside = 0;
      for (int k = 0; k < m; ++k) {
        const Vec2 p = centre + half[k];
        if (p.x < kBorder || p.y < kBorder || p.x > width_ - 1 - kBorder ||
            p.y > height_ - 1 - kBorder) {
          continue;
        }
        ++inside;
        // EdgeNear(edges_, width_, height_, p), p being inside the image.
        hit += near[static_cast<std::size_t>(RoundToPixel(p.y)) * row +
                    static_cast<std::size_t>(RoundToPixel(p.x))];
      }
      if (inside < kMinFarRimInside * m) continue;
      const double sup = static_cast<double>(hit) / inside;
      // Ties: the farther rim (the silhouette is the outermost), then the larger.
      if (sup > support ||
          (sup == support && t > Distance(Vec2{far.cx, far.cy}, Vec2{cap.cx, cap.cy}))) {
        support = sup;
        far = cap;
        far.cx = centre.x;
        far.cy = centre.y;
        far.a = c.a;
        far.b = c.b;
      }
    }
  }
  if (support < options_.min_far_support) return;
  if (Known(e, CylinderId::kInvalid, ej.line(a), ej.line(b), Vec2{far.cx, far.cy})) return;
  const double interior = options_.max_interior_edges < 1 ? Interior(edges_, width_, height_, cap,
                                                                     far, options_.interior_shrink)
                                                          : -1.0;
  if (interior > options_.max_interior_edges) return;
  // One contrast sign along the silhouette (measured only when asked for).
  Polarity polarity;
  if (options_.min_polarity > 0) {
    const std::array<Vec2, 2> far_vertex = {EllipseVertex(far, 0), EllipseVertex(far, 1)};
    for (int k = 0; k < 2; ++k) {
      Vec2 n{-dir.y, dir.x};
      if (Dot(n, v[1 - k] - v[k]) > 0) n = n * -1.0;
      polarity.CountSegment(gradient_, v[k], far_vertex[k], n);
    }
    const auto rim_half = [&](const Ellipse& rim, Vec2 side) {
      const Vec2 ax = EllipseAxis(rim), nx{-ax.y, ax.x};
      const int m =
          std::max(16, static_cast<int>(2 * kPi * std::sqrt((rim.a * rim.a + rim.b * rim.b) / 2)));
      for (int k = 0; k < m; ++k) {
        const double t = 2 * kPi * k / m;
        const Vec2 p = EllipsePoint(rim, t);
        if (Dot(p - Vec2{rim.cx, rim.cy}, side) <= 0) continue;
        polarity.Count(gradient_, p,
                       Normalized(ax * (std::cos(t) / rim.a) + nx * (std::sin(t) / rim.b)));
      }
    };
    rim_half(far, dir);
    rim_half(cap, dir * -1.0);
  }
  if (polarity.consistency() < options_.min_polarity) return;
  // A curved body under any light that is not head-on shades across its axis and not along
  // it; a box's flat face does neither, print both (see CylinderOptions::min_body_shading).
  const Shading shading = BodyShading(gradient_, cap, far, axis);
  if (!ShadedEnough(g, e, shading, options_)) return;
  const double rim = support * kPi * std::sqrt((far.a * far.a + far.b * far.b) / 2);
  // Only the caps count: the sides are bounded by the search, not measured.
  const double evidence = g.ellipse_score(e) + rim;
  const double sig = evidence * std::max(0.0, 1 - geometry / (6 * options_.max_angle));
  const CylinderId id = store_.Append(CylinderKind::kOneCap, cap, far, e, CylinderId::kInvalid,
                                      ej.line(at[0]), ej.line(at[1]), static_cast<float>(geometry),
                                      static_cast<float>(support), static_cast<float>(sig));
  store_.set_interior(id, static_cast<float>(interior));
  store_.set_polarity(
      id, options_.min_polarity > 0 ? static_cast<float>(polarity.consistency()) : -1.0f);
  store_.set_shading(id, static_cast<float>(shading.across));
  out.push_back(id);
}

void CylinderFormer::OnEllipses(const LineGrouper& g, const ArcStore* arcs,
                                std::vector<CylinderId>& out) {
  out.clear();
  if (options_.silhouettes) {
    for (uint32_t e = 0; e < g.ellipse_count(); ++e) TrySilhouette(g, e, out);
  }
  if (options_.rims && arcs != nullptr) TryRims(*arcs, out);
  if (!out.empty()) Mask();
}

void CylinderFormer::TrySilhouette(const LineGrouper& g, uint32_t e, std::vector<CylinderId>& out) {
  const Ellipse& s = g.ellipse(e);
  if (s.b < options_.min_silhouette_roundness * s.a ||
      s.b > options_.max_silhouette_roundness * s.a) {
    return;
  }
  if (g.ellipse_cap_only(e) && !options_.silhouettes_on_cap_candidates) return;
  FormFromSilhouette(s, CylinderKind::kSilhouette, e, g.ellipse_score(e), 0.0, 0.0, out);
}

void CylinderFormer::TryRims(const ArcStore& arcs, std::vector<CylinderId>& out) {
  rim_arcs_.clear();
  for (uint32_t i = 0; i < arcs.Size(); ++i) {
    const ArcGeometry& a = arcs.geometry(ArcId(i));
    if (a.span >= options_.min_rim_span && a.span < kCurveTwoPi - options_.min_rim_span &&
        a.r >= kMinRimRadius && a.r <= kMaxRimRadius) {
      rim_arcs_.push_back(i);
    }
  }
  // By centre x, so that each arc meets only those whose centres can be close enough: two
  // rims' centres lie at most kMaxRimSideRatio diameters of the larger cap apart.
  std::sort(rim_arcs_.begin(), rim_arcs_.end(), [&](uint32_t i, uint32_t j) {
    const float xi = arcs.geometry(ArcId(i)).cx, xj = arcs.geometry(ArcId(j)).cx;
    return xi != xj ? xi < xj : i < j;
  });
  const double reach = kMaxRimSideRatio * 2 * kMaxRimRadius;
  const double cos_axis = std::cos(options_.max_rim_axis_angle);
  for (std::size_t x = 0; x < rim_arcs_.size(); ++x) {
    const ArcGeometry& p = arcs.geometry(ArcId(rim_arcs_[x]));
    const Vec2 cp{p.cx, p.cy};
    const double mp = p.start_angle + p.span / 2;
    const Vec2 up{std::cos(mp), std::sin(mp)};  // p's middle, from its centre
    for (std::size_t y = x + 1; y < rim_arcs_.size(); ++y) {
      const ArcGeometry& q = arcs.geometry(ArcId(rim_arcs_[y]));
      if (q.cx - p.cx > reach) break;
      if (std::abs(q.cy - p.cy) > reach) continue;
      if (std::min(p.r, q.r) < options_.min_rim_radius_ratio * std::max(p.r, q.r)) continue;
      if (std::max(p.span, q.span) < options_.min_near_rim_span) continue;
      const Vec2 cq{q.cx, q.cy};
      const double d = Distance(cp, cq);
      const double r = (p.r + q.r) / 2;  // the caps' semi-major axis A
      // The sides (about d long) at least min_side_ratio of a cap's diameter, and at most
      // kMaxRimSideRatio of it: longer sides are lines (ways 1 and 2).
      if (d <= 0 || d < options_.min_side_ratio * 2 * r || d > kMaxRimSideRatio * 2 * r) continue;
      const Vec2 u = (cp - cq) * (1 / d);  // from q's centre to p's
      const double mq = q.start_angle + q.span / 2;
      const Vec2 uq{std::cos(mq), std::sin(mq)};
      if (Dot(up, u) < cos_axis || Dot(uq, u) > -cos_axis) continue;
      // S: through both arcs' outermost points along u, as wide as the caps.
      // (S.a = (d + p.r + q.r) / 2 > S.b = r for d > 0.)
      const Ellipse s = SilhouetteThrough(cp + u * p.r, cq - u * q.r, r);
      const Vec2 c{s.cx, s.cy};
      const CylinderId id =
          FormFromSilhouette(s, CylinderKind::kRims, CylinderId::kInvalid,
                             arcs.length(ArcId(rim_arcs_[x])) + arcs.length(ArcId(rim_arcs_[y])),
                             kMinRimCapRatio, 0.0, out);
      if (!id.valid()) continue;
      // The near cap is the one on the end way 3 chose: its centre on p's side of S's.
      const Ellipse& near = store_.cap(id, 0);
      const bool p_near = Dot(Vec2{near.cx, near.cy} - c, u) > 0;
      store_.set_arcs(id, p_near ? rim_arcs_[x] : rim_arcs_[y],
                      p_near ? rim_arcs_[y] : rim_arcs_[x]);
    }
  }
  if (options_.near_rims) TryNearRims(arcs, out);
}

double CylinderFormer::SideReach(Vec2 from, Vec2 u, double longest) const {
  double reach = 0;
  int gap = 0;
  for (double t = 1; t <= longest; t += 1) {
    if (EdgeNear(edges_, width_, height_, from + u * t)) {
      reach = t;
      gap = 0;
    } else if (++gap > kMaxSideGap) {
      break;
    }
  }
  return reach;
}

void CylinderFormer::TryNearRims(const ArcStore& arcs, std::vector<CylinderId>& out) {
  for (const uint32_t a : rim_arcs_) {
    const ArcGeometry& g = arcs.geometry(ArcId(a));
    if (g.span < options_.min_near_rim_span) continue;
    const Vec2 c{g.cx, g.cy};
    const double r = g.r;  // the cap's semi-major axis A
    if (r < options_.min_near_rim_radius) continue;
    const double mid = g.start_angle + g.span / 2;
    // The body lies opposite the arc's middle; the axis within max_rim_axis_angle of that,
    // where the sides from the cap's vertices reach farthest, both of them.
    double best_reach = 0, best_phi = 0;
    const int steps = static_cast<int>(std::floor(options_.max_rim_axis_angle / kAxisStep));
    const double longest = kMaxRimSideRatio * 2 * r;
    for (int k = -steps; k <= steps; ++k) {
      const double phi = mid + kPi + k * kAxisStep;
      const Vec2 u{std::cos(phi), std::sin(phi)}, n{-u.y, u.x};
      const double r0 = SideReach(c + n * r, u, longest), r1 = SideReach(c - n * r, u, longest);
      if (std::min(r0, r1) < options_.min_side_balance * std::max(r0, r1)) continue;
      const double reach = (r0 + r1) / 2;
      if (reach > best_reach + 1e-9) {
        best_reach = reach;
        best_phi = phi;
      }
    }
    // Sides clear of the near rim's own edgels (kMinNearRimSides), and of a cap's diameter
    // at least min_side_ratio.
    if (best_reach < std::max(options_.min_side_ratio * 2 * r, kMinNearRimSides * r)) continue;
    const Vec2 u{std::cos(best_phi), std::sin(best_phi)};
    // S from the arc's outermost point to the far cap's, taken as round as the arc (the far
    // rim unseen: beyond an occluder, or too faint for an arc).
    const Vec2 outer_near = c - u * r;
    // (S.a = best_reach / 2 + r > S.b = r.)
    const Ellipse s = SilhouetteThrough(outer_near, c + u * (best_reach + r), r);
    const Vec2 m{s.cx, s.cy};
    const double near_side = Dot(outer_near - m, EllipseAxis(s)) > 0 ? 1.0 : -1.0;
    const CylinderId id =
        FormFromSilhouette(s, CylinderKind::kNearRim, CylinderId::kInvalid,
                           arcs.length(ArcId(a)) + 2 * best_reach, kMinRimCapRatio, near_side, out);
    if (id.valid()) store_.set_arcs(id, a, CylinderId::kInvalid);
  }
}

CylinderId CylinderFormer::FormFromSilhouette(const Ellipse& s, CylinderKind kind, uint32_t ellipse,
                                              double evidence, double min_ratio, double near_side,
                                              std::vector<CylinderId>& out) {
  const Vec2 u = EllipseAxis(s), n{-u.y, u.x}, c{s.cx, s.cy};
  const double big_a = s.b;  // the caps' semi-major axis, across the cylinder's axis
  double best = -1, best_b = 0, best_side = 1;
  int best_m = 0;
  const double first = std::max(kMinSilhouetteRatio, min_ratio);
  const double step = std::min(0.1, kInnerRimStep / big_a);
  const int steps = static_cast<int>(std::floor((1 - first) / step + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double big_b = (first + i * step) * big_a;
    const double h = s.a - big_b;  // each cap's centre from S's centre
    // The sides, 2 h long, at least min_side_ratio of a cap's diameter (the L2 check).
    if (2 * h < options_.min_side_ratio * 2 * big_a) continue;
    const double perimeter = kPi * std::sqrt((big_a * big_a + big_b * big_b) / 2);  // half
    const int m = std::clamp(static_cast<int>(perimeter * (1 - 2 * kInnerRimMargin / kPi)), 8,
                             kInnerRimPoints);
    for (const double side : {1.0, -1.0}) {
      if (side * near_side < 0) continue;  // the near end is known
      // The near cap's centre is c + side h u; its inner rim bulges toward -side u.
      const Vec2 near = c + u * (side * h);
      // The rim sample k (t its parameter) and its tangent.
      const auto rim = [&](int k, Vec2& tangent) {
        const double t = kInnerRimMargin + (kPi - 2 * kInnerRimMargin) * (k + 0.5) / m;
        const double ct = std::cos(t), st = std::sin(t);
        tangent = n * (-big_a * st) - u * (side * big_b * ct);
        return near + n * (big_a * ct) - u * (side * big_b * st);
      };
      int hit = 0, used = 0;
      for (int k = 0; k < m; ++k) {
        Vec2 tangent;
        const Vec2 p = rim(k, tangent);
        // Only where S's own edgels cannot count for the rim.
        if (SilhouetteGap(s, p) < kInnerRimClearance) continue;
        ++used;
        hit += EdgeNear(edges_, width_, height_, p) ? 1 : 0;
      }
      if (used < kMinInnerRimSamples) continue;
      const double sup = static_cast<double>(hit) / used;
      // Only a rim that would be the best and good enough needs its control (the same result
      // as measuring every one, at a third of the cost).
      if (sup <= best || sup < options_.min_inner_support) continue;
      // The control: the same rim moved off itself both ways along its normal. A rim among
      // edgels everywhere (texture) covers them as well as itself.
      int control = 0, control_used = 0;
      for (int k = 0; k < m; ++k) {
        Vec2 tangent;
        const Vec2 p = rim(k, tangent);
        if (SilhouetteGap(s, p) < kInnerRimClearance) continue;
        const Vec2 off = Normalized(Vec2{-tangent.y, tangent.x}) * kInnerRimControl;
        for (const Vec2 q : {p + off, p - off}) {
          // A control point near S would count S's edgels.
          if (SilhouetteGap(s, q) < kInnerRimClearance) continue;
          ++control_used;
          control += EdgeNear(edges_, width_, height_, q) ? 1 : 0;
        }
      }
      const double ctl = control_used > 0 ? static_cast<double>(control) / control_used : 0.0;
      if (sup - ctl < options_.min_inner_contrast) continue;
      best = sup;
      best_b = big_b;
      best_side = side;
      best_m = used;
    }
  }
  if (best < options_.min_inner_support) return CylinderId();
  const double h = s.a - best_b;
  Ellipse cap0;
  cap0.a = big_a;
  cap0.b = best_b;
  cap0.angle = std::fmod(s.angle + kHalfPi, kPi);
  Ellipse cap1 = cap0;
  const Vec2 p0 = c + u * (best_side * h), p1 = c - u * (best_side * h);
  cap0.cx = p0.x;
  cap0.cy = p0.y;
  cap1.cx = p1.x;
  cap1.cy = p1.y;
  // The near cap's face is one flat disc: no edgels inside (a printed ring's hole is an
  // ellipse's inner rim too, but its near half crosses the face).
  {
    std::array<Vec2, kCapFacePoints> face;
    for (int i = 0; i < kCapFacePoints; ++i) {
      face[i] = EllipsePoint(cap0, kCurveTwoPi * i / kCapFacePoints);
    }
    if (InteriorEdgeFraction(edges_, width_, height_, face, kCapFaceShrink) >
        options_.max_cap_face_edges) {
      return CylinderId();
    }
  }
  // The body, between the near cap's inner rim and the far rim, is a smooth surface: texture
  // and the corners of other things cross it.
  const Body body = SilhouetteBody(edges_, width_, height_, gradient_, s, cap0, n);
  if (kind == CylinderKind::kRims || kind == CylinderKind::kNearRim) {
    if (body.edges > options_.max_rims_body_edges) return CylinderId();
    if (body.across >= 0 && body.along > options_.max_rims_body_along * body.across) {
      return CylinderId();
    }
  }
  const double interior = options_.max_interior_edges < 1 ? Interior(edges_, width_, height_, cap0,
                                                                     cap1, options_.interior_shrink)
                                                          : -1.0;
  if (interior > options_.max_interior_edges) return CylinderId();
  // The silhouette's supported perimeter and the inner rim's supported samples.
  const double sig = evidence + best * best_m;
  const CylinderId id =
      store_.Append(kind, cap0, cap1, ellipse, CylinderId::kInvalid, CylinderId::kInvalid,
                    CylinderId::kInvalid, 0.0f, static_cast<float>(best), static_cast<float>(sig));
  store_.set_interior(id, static_cast<float>(interior));
  store_.set_body_edges(id, static_cast<float>(body.edges));
  store_.set_shading(id, static_cast<float>(body.across));
  out.push_back(id);
  return id;
}

void CylinderFormer::Mask() {
  MaskByOverlap<CylinderId>(store_, order_, options_.mask_overlap, [&](CylinderId c) {
    Box b;
    b.Add(store_.cap(c, 0));
    b.Add(store_.cap(c, 1));
    return b;
  });
}

}  // namespace gestalt
