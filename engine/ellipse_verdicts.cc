#include "engine/ellipse_verdicts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>

#include "engine/ext_ellipses.h"
#include "engine/geometry.h"

namespace gestalt {
namespace {

constexpr int kEllipseVertices = 64;  // inscribed polygon: area 1 - sin(2pi/64)/(2pi/64) = 0.16 %
// Clipping a polygon of n vertices by one of m leaves at most n + m: an ellipse by a
// cylinder's outline.
constexpr std::size_t kMaxClip = kEllipseVertices + 4 * CylinderStore::kOutlinePoints;

using Polygon = std::array<Vec2, kMaxClip>;

std::size_t EllipsePolygon(const Ellipse& e, int n, std::span<Vec2> out) {
  for (int i = 0; i < n; ++i) out[i] = EllipsePoint(e, 2 * std::numbers::pi * i / n);
  return static_cast<std::size_t>(n);
}

// Area of the intersection of two convex polygons, both with positive shoelace area (image
// coordinates: clockwise on screen), by Sutherland-Hodgman clipping of `a` by `b`'s edges.
double ConvexIntersectionArea(std::span<const Vec2> a, std::span<const Vec2> b) {
  Polygon in, out;
  std::size_t n = a.size();
  std::copy(a.begin(), a.end(), in.begin());
  for (std::size_t j = 0; j < b.size() && n > 0; ++j) {
    const Vec2 c1 = b[j], c2 = b[(j + 1) % b.size()], edge = c2 - c1;
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 p = in[i], q = in[(i + 1) % n];
      const double sp = Cross(edge, p - c1), sq = Cross(edge, q - c1);
      if (sp >= 0 && m < out.size()) out[m++] = p;
      if ((sp >= 0) != (sq >= 0) && m < out.size()) out[m++] = p + (q - p) * (sp / (sp - sq));
    }
    n = m;
    std::copy(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(m), in.begin());
  }
  return n >= 3 ? PolygonArea(std::span<const Vec2>(in.data(), n)) : 0.0;
}

double ConvexOverlap(std::span<const Vec2> a, std::span<const Vec2> b) {
  const double inter = ConvexIntersectionArea(a, b);
  const double uni = PolygonArea(a) + PolygonArea(b) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace

Status EllipseVerdictOptions::Validate() const {
  if (Status s = InRange("verdicts.silhouette_overlap", silhouette_overlap, 0, 1); !s.ok()) {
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
                   const EllipseVerdictOptions& o, EllipseVerdicts& out,
                   const EllipseStore* store) {
  const uint32_t n = g.ellipse_count();
  out.verdict.assign(n, EllipseVerdict::kReported);
  out.by.assign(n, CylinderId());
  for (uint32_t e = 0; e < n; ++e) {
    if (g.ellipse_cap_only(e)) out.verdict[e] = EllipseVerdict::kCandidate;
  }
  // The unmasked cylinders, strongest first: the first to claim an ellipse is recorded.
  out.order.clear();
  for (uint32_t k = 0; k < cylinders.Size(); ++k) {
    if (!cylinders.masked(CylinderId(k))) out.order.push_back(k);
  }
  std::stable_sort(out.order.begin(), out.order.end(), [&](uint32_t l, uint32_t r) {
    return cylinders.sig(CylinderId(l)) > cylinders.sig(CylinderId(r));
  });
  std::array<Vec2, 2 * CylinderStore::kOutlinePoints> caps;
  std::array<Vec2, 4 * CylinderStore::kOutlinePoints> hull;
  Polygon ep;
  for (const uint32_t k : out.order) {
    const CylinderId c(k);
    const uint32_t cap0 = cylinders.ellipse(c, 0);
    const auto confirmable = [&](uint32_t e) {
      if (g.ellipse_strip(e)) return o.strip_caps;
      return store != nullptr && store->support(g.ellipse_id(e)) >= o.min_arc_cap_support;
    };
    if (cylinders.kind(c) == CylinderKind::kOneCap && cap0 < n && g.ellipse_cap_only(cap0) &&
        out.verdict[cap0] == EllipseVerdict::kCandidate && confirmable(cap0)) {
      out.verdict[cap0] = EllipseVerdict::kConfirmedCap;
      out.by[cap0] = c;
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
}

}  // namespace gestalt
