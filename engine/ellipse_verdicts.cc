#include "engine/ellipse_verdicts.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>

#include "engine/ext_ellipses.h"
#include "engine/geometry.h"
#include "kernels/edges.h"
#include "kernels/fast_math.h"

namespace gestalt {
namespace {

constexpr int kEllipseVertices = 64;  // inscribed polygon: area 1 - sin(2pi/64)/(2pi/64) = 0.16 %
// Clipping a polygon of n vertices by one of m leaves at most n + m: an ellipse by a
// cylinder's outline.
constexpr std::size_t kMaxClip = kEllipseVertices + 4 * CylinderStore::kOutlinePoints;

using Polygon = std::array<Vec2, kMaxClip>;

// InteriorShading. The interior sampled out to this fraction of the ellipse's size: the 5 x 5
// gradient operator reaches 2 px, so at a minor semi-axis of kShadingMinMinorPx the samples
// stay a pixel clear of the rim's own response.
constexpr double kShadingExtent = 0.75;
constexpr double kShadingMinMinorPx = 4.0;
// At most about this many interior samples (a stride over the pixels of large ellipses), and
// the rim's contrast read at kRimSamples points, within kRimReachPx across the rim.
constexpr double kShadingMaxSamples = 1200.0;
constexpr int kRimSamples = 32;
constexpr int kRimReachPx = 2;
constexpr std::size_t kShadingMinSamples = 12;  // over twice the quadratic's five unknowns
// A linear ramp of one grey level per pixel reads 128 through the 5 x 5 operator (16, the
// smoothing's sum, times 8, the derivative taps' moment); a step of one grey level peaks at
// kGradientScale (16 x 3).
constexpr double kRampScale = 128.0;

std::size_t EllipsePolygon(const Ellipse& e, int n, std::span<Vec2> out) {
  for (int i = 0; i < n; ++i) out[i] = EllipsePoint(e, 2 * std::numbers::pi * i / n);
  return static_cast<std::size_t>(n);
}

double ConvexOverlap(std::span<const Vec2> a, std::span<const Vec2> b) {
  const double inter = ConvexIntersectionArea<kMaxClip>(a, b);
  const double uni = PolygonArea(a) + PolygonArea(b) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace

double InteriorShading(const EdgeMapView& g, const Ellipse& e) {
  if (g.gx == nullptr || g.gy == nullptr || e.b < kShadingMinMinorPx) return -1;
  // Brightness I = c1 x + c2 y + c3 x^2 + c4 x y + c5 y^2 in coordinates scaled by the major
  // semi-axis about the centre; its gradient (per scaled unit, a x grey levels per pixel) is
  // linear in c, two rows of normal equations per sample.
  const Vec2 u = EllipseAxis(e), n{-u.y, u.x};
  const double ra = e.a * kShadingExtent, rb = e.b * kShadingExtent;
  const double stride = std::max(1.0, std::sqrt(std::numbers::pi * ra * rb / kShadingMaxSamples));
  const double reach = ra;  // the interior lies within ra of the centre
  const long x0 = std::max(0L, RoundToPixel(e.cx - reach)),
             x1 = std::min<long>(g.width - 1, RoundToPixel(e.cx + reach));
  const long y0 = std::max(0L, RoundToPixel(e.cy - reach)),
             y1 = std::min<long>(g.height - 1, RoundToPixel(e.cy + reach));
  // Per sample the two gradient rows are rx = (1, 0, 2x, y, 0) and ry = (0, 1, 0, x, 2y), and
  // the monomials (x, y, x^2, xy, y^2): the normal equations and the fit's spread need only
  // the sums of the monomials of degree 1 to 4 and five gradient sums, accumulated here.
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  double sxxx = 0, sxxy = 0, sxyy = 0, syyy = 0;
  double sxxxx = 0, sxxxy = 0, sxxyy = 0, sxyyy = 0, syyyy = 0;
  double g1 = 0, g2 = 0, g3 = 0, g4 = 0, g5 = 0;
  std::size_t samples = 0;
  const double scale = e.a / kRampScale;  // gradient units -> grey levels per scaled unit
  for (double fy = static_cast<double>(y0); fy <= static_cast<double>(y1); fy += stride) {
    for (double fx = static_cast<double>(x0); fx <= static_cast<double>(x1); fx += stride) {
      const long px = RoundToPixel(fx), py = RoundToPixel(fy);
      const Vec2 d{static_cast<double>(px) - e.cx, static_cast<double>(py) - e.cy};
      const double du = Dot(d, u) / ra, dv = Dot(d, n) / rb;
      if (du * du + dv * dv > 1.0) continue;
      const std::size_t i = static_cast<std::size_t>(py) * static_cast<std::size_t>(g.width) +
                            static_cast<std::size_t>(px);
      const double x = d.x / e.a, y = d.y / e.a;
      const double gx = g.gx[i] * scale, gy = g.gy[i] * scale;
      const double xx = x * x, xy = x * y, yy = y * y;
      sx += x, sy += y, sxx += xx, sxy += xy, syy += yy;
      sxxx += xx * x, sxxy += xx * y, sxyy += x * yy, syyy += yy * y;
      sxxxx += xx * xx, sxxxy += xx * xy, sxxyy += xx * yy, sxyyy += xy * yy, syyyy += yy * yy;
      g1 += gx, g2 += gy, g3 += x * gx, g4 += y * gx + x * gy, g5 += y * gy;
      ++samples;
    }
  }
  if (samples < kShadingMinSamples) return -1;
  const double count = static_cast<double>(samples);
  // normal = sum of rx rx^T + ry ry^T, rhs = sum of rx gx + ry gy.
  Eigen::Matrix<double, 5, 5> normal;
  normal << count, 0, 2 * sx, sy, 0,        //
      0, count, 0, sx, 2 * sy,              //
      2 * sx, 0, 4 * sxx, 2 * sxy, 0,       //
      sy, sx, 2 * sxy, sxx + syy, 2 * sxy,  //
      0, 2 * sy, 0, 2 * sxy, 4 * syy;
  const Eigen::Matrix<double, 5, 1> rhs(g1, g2, 2 * g3, g4, 2 * g5);
  const Eigen::Matrix<double, 5, 1> m1(sx, sy, sxx, sxy, syy);
  Eigen::Matrix<double, 5, 5> m2;       // sum of mono mono^T
  m2 << sxx, sxy, sxxx, sxxy, sxyy,     //
      sxy, syy, sxxy, sxyy, syyy,       //
      sxxx, sxxy, sxxxx, sxxxy, sxxyy,  //
      sxxy, sxyy, sxxxy, sxxyy, sxyyy,  //
      sxyy, syyy, sxxyy, sxyyy, syyyy;
  const Eigen::Matrix<double, 5, 1> c = normal.ldlt().solve(rhs);
  const double mean = c.dot(m1) / count;
  const double spread = std::sqrt(std::max(0.0, c.dot(m2 * c) / count - mean * mean));
  // The rim's contrast: per rim point the strongest gradient across the rim within reach.
  std::array<double, kRimSamples> rim{};
  int rims = 0;
  for (int k = 0; k < kRimSamples; ++k) {
    const double t = 2 * std::numbers::pi * k / kRimSamples;
    const Vec2 p = EllipsePoint(e, t);
    // The outward normal: the gradient of the implicit form, (cos t / a, sin t / b) in the
    // ellipse's frame.
    Vec2 normal_dir = u * (std::cos(t) / e.a) + n * (std::sin(t) / e.b);
    normal_dir = normal_dir * (1.0 / Hypot(normal_dir.x, normal_dir.y));
    double best = -1;
    for (int r = -kRimReachPx; r <= kRimReachPx; ++r) {
      const Vec2 q = p + normal_dir * static_cast<double>(r);
      const long qx = RoundToPixel(q.x), qy = RoundToPixel(q.y);
      if (qx < 0 || qy < 0 || qx >= g.width || qy >= g.height) continue;
      const std::size_t i = static_cast<std::size_t>(qy) * static_cast<std::size_t>(g.width) +
                            static_cast<std::size_t>(qx);
      best = std::max(best, std::abs(g.gx[i] * normal_dir.x + g.gy[i] * normal_dir.y));
    }
    if (best >= 0) rim[rims++] = best;
  }
  if (rims == 0) return -1;
  std::nth_element(rim.begin(), rim.begin() + rims / 2, rim.begin() + rims);
  const double contrast = rim[rims / 2] / kGradientScale;
  if (contrast < 1.0) return -1;  // under one grey level: no rim to compare with
  return spread / contrast;
}

Status EllipseVerdictOptions::Validate() const {
  if (Status s = InRange("verdicts.silhouette_overlap", silhouette_overlap, 0, 1); !s.ok()) {
    return s;
  }
  if (Status s = InRange("verdicts.min_axis_ratio", min_axis_ratio, 0, 1); !s.ok()) return s;
  if (Status s = InRange("verdicts.flat_max_minor_px", flat_max_minor_px, 0, 1e9); !s.ok()) {
    return s;
  }
  if (Status s = InRange("verdicts.max_interior_shading", max_interior_shading, 0, kShadingOff);
      !s.ok()) {
    return s;
  }
  if (Status s = InRange("verdicts.duplicate_overlap", duplicate_overlap, 0.01, 2); !s.ok()) {
    return s;
  }
  return InRange("verdicts.min_arc_cap_support", min_arc_cap_support, 0, 2);
}

const char* EllipseVerdictName(EllipseVerdict v) {
  switch (v) {
    case EllipseVerdict::kReported:
      return "reported";
    case EllipseVerdict::kSilhouette:
      return "silhouette";
    case EllipseVerdict::kCandidate:
      return "candidate";
    case EllipseVerdict::kConfirmedCap:
      return "confirmed_cap";
    case EllipseVerdict::kFlat:
      return "flat";
    case EllipseVerdict::kShaded:
      return "shaded";
    case EllipseVerdict::kDuplicate:
      return "duplicate";
  }
  return "?";
}

double EllipseOverlap(const Ellipse& a, const Ellipse& b) {
  Polygon pa, pb;
  const std::size_t na = EllipsePolygon(a, kEllipseVertices, pa);
  const std::size_t nb = EllipsePolygon(b, kEllipseVertices, pb);
  return ConvexOverlap(std::span<const Vec2>(pa.data(), na), std::span<const Vec2>(pb.data(), nb));
}

void JudgeEllipses(const LineGrouper& g, const CylinderStore& cylinders,
                   const EllipseVerdictOptions& o, EllipseVerdicts& out, const EllipseStore* store,
                   const EdgeMapView& gradient, double min_body_shading) {
  const uint32_t n = g.ellipse_count();
  out.verdict.assign(n, EllipseVerdict::kReported);
  out.by.assign(n, CylinderId());
  out.shading.assign(n, -1.0f);
  out.held.assign(n, 0);
  out.duplicate_of.assign(n, EllipseVerdicts::kNone);
  for (uint32_t e = 0; e < n; ++e) {
    const Ellipse& el = g.ellipse(e);
    if (g.ellipse_cap_only(e)) {
      out.verdict[e] = EllipseVerdict::kCandidate;
    } else if (el.b < o.min_axis_ratio * el.a && el.b < o.flat_max_minor_px) {
      out.verdict[e] = EllipseVerdict::kFlat;
    }
  }
  // The unmasked cylinders, strongest first: the first to claim an ellipse is recorded.
  out.order.clear();
  for (uint32_t k = 0; k < cylinders.Size(); ++k) {
    if (!cylinders.masked(CylinderId(k))) out.order.push_back(k);
  }
  // std::sort with the index as tie-break is the stable order without stable_sort's
  // temporary buffer (an allocation per frame).
  std::sort(out.order.begin(), out.order.end(), [&](uint32_t l, uint32_t r) {
    const float sl = cylinders.sig(CylinderId(l)), sr = cylinders.sig(CylinderId(r));
    return sl != sr ? sl > sr : l < r;
  });
  std::array<Vec2, 2 * CylinderStore::kOutlinePoints> caps;
  std::array<Vec2, 4 * CylinderStore::kOutlinePoints> hull;
  Polygon ep;
  for (const uint32_t k : out.order) {
    const CylinderId c(k);
    const auto confirmable = [&](uint32_t e) {
      if (g.ellipse_strip(e)) return o.strip_caps;
      if (out.verdict[e] == EllipseVerdict::kFlat) {
        const float shading = cylinders.shading(c);
        return shading < 0 || shading >= min_body_shading;
      }
      return store != nullptr && store->support(g.ellipse_id(e)) >= o.min_arc_cap_support;
    };
    const CylinderKind kind = cylinders.kind(c);
    for (int cap = 0; cap < 2; ++cap) {
      const uint32_t e = cylinders.ellipse(c, cap);
      if (e >= n) continue;
      out.held[e] = 1;
      // A one-cap cylinder asks about its cap's candidate or flat ellipse; a two-cap one
      // (two_cap_caps) about the arcs' candidates at either end (a strip's body needs the
      // one-cap test).
      const EllipseVerdict v = out.verdict[e];
      const bool asked =
          kind == CylinderKind::kOneCap
              ? cap == 0 && (v == EllipseVerdict::kCandidate || v == EllipseVerdict::kFlat)
              : kind == CylinderKind::kTwoCaps && o.two_cap_caps &&
                    v == EllipseVerdict::kCandidate && !g.ellipse_strip(e);
      if (asked && confirmable(e)) {
        out.verdict[e] = EllipseVerdict::kConfirmedCap;
        out.by[e] = c;
      }
    }
    if (!o.silhouettes) continue;
    const std::size_t nh = cylinders.OutlineInto(c, caps, hull);
    const std::span<const Vec2> outline(hull.data(), nh);
    const double outline_area = PolygonArea(outline);
    Vec2 lo = hull[0], hi = hull[0];
    for (const Vec2& p : outline) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    for (uint32_t e = 0; e < n; ++e) {
      if (out.verdict[e] != EllipseVerdict::kReported) continue;
      // Cheap necessary conditions first: an overlap of t needs areas within a factor t of
      // each other, and (above 0.5) the ellipse's centre inside the outline's box -- else half
      // of the ellipse lies outside it.
      const Ellipse& el = g.ellipse(e);
      const double area = std::numbers::pi * el.a * el.b;
      if (area < o.silhouette_overlap * outline_area ||
          o.silhouette_overlap * area > outline_area) {
        continue;
      }
      if (o.silhouette_overlap > 0.5 &&
          (el.cx < lo.x || el.cx > hi.x || el.cy < lo.y || el.cy > hi.y))
        continue;
      const std::size_t ne = EllipsePolygon(el, kEllipseVertices, ep);
      if (ConvexOverlap(std::span<const Vec2>(ep.data(), ne), outline) < o.silhouette_overlap) {
        continue;
      }
      if (EllipseOverlap(el, cylinders.cap(c, 0)) >= o.silhouette_overlap ||
          EllipseOverlap(el, cylinders.cap(c, 1)) >= o.silhouette_overlap) {
        continue;  // one of its caps
      }
      out.verdict[e] = EllipseVerdict::kSilhouette;
      out.by[e] = c;
    }
  }
  // Curved bodies' outlines: the reported ellipses no cylinder holds (a cap is flat by the
  // cylinder's own evidence; a silhouette is settled above).
  if (gradient.gx != nullptr && o.max_interior_shading < kShadingOff) {
    for (uint32_t e = 0; e < n; ++e) {
      if (out.verdict[e] != EllipseVerdict::kReported || out.held[e] != 0) continue;
      const double s = InteriorShading(gradient, g.ellipse(e));
      out.shading[e] = static_cast<float>(s);
      if (s > o.max_interior_shading) out.verdict[e] = EllipseVerdict::kShaded;
    }
  }
  // Duplicates among what is left reported, the stronger (earlier) kept. An overlap of t needs
  // areas within a factor t of each other.
  if (o.duplicate_overlap > 1) return;
  for (uint32_t e = 0; e < n; ++e) {
    if (!IsReported(out.verdict[e])) continue;
    const Ellipse& el = g.ellipse(e);
    const double area = el.a * el.b;
    for (uint32_t k = 0; k < e; ++k) {
      if (!IsReported(out.verdict[k])) continue;
      const Ellipse& ek = g.ellipse(k);
      const double area_k = ek.a * ek.b;
      if (area < o.duplicate_overlap * area_k || area_k < o.duplicate_overlap * area) continue;
      const double reach = el.a + ek.a;  // farther apart, they do not touch
      if (std::abs(el.cx - ek.cx) > reach || std::abs(el.cy - ek.cy) > reach) continue;
      if (EllipseOverlap(el, ek) >= o.duplicate_overlap) {
        out.verdict[e] = EllipseVerdict::kDuplicate;
        out.by[e] = CylinderId();
        out.duplicate_of[e] = k;
        break;
      }
    }
  }
}

}  // namespace gestalt
