// Extended ellipses (reference vs3-algorithms.md 9.1): an ellipse with the lines attached to
// its vertices by E-junctions ("extLines") and the lines reachable from those through chains
// of collinearities ("colLines"). We do not copy them into a store of their own: the
// grouper's E-junction lists are the extLines, and the collinearity chains are walked when a
// cylinder or cone former needs them (ChainFar), so a T-split or a new collinearity is seen
// at once without the reference's recomputation.
//
// Also here: the helpers the curved-shape formers share (points on an ellipse, edgels near a
// point, contrast polarity, overlap masking, edgels inside an outline).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/geometry.h"
#include "engine/line_grouping.h"
#include "kernels/edges.h"

namespace gestalt {

// The far end of the chain that starts at line `original`'s end `near` and continues through
// collinearities at the far end: at each far end, the collinear partner whose far end lies
// farthest from the chain's start is taken, up to kMaxChainLines lines. `piece` and `end` are
// the line piece and end where the chain stops; `lines` how many it holds.
struct ChainEnd {
  Vec2 point;
  uint32_t piece = 0;
  int end = 0;
  int lines = 1;
};
inline constexpr int kMaxChainLines = 8;  // bounds the walk; chains of 2-3 are typical
inline constexpr double kCurveTwoPi = 6.283185307179586;

inline Vec2 LineEndPoint(const LineStore& lines, uint32_t piece, int end) {
  const LineId id(piece);
  return end == 0 ? Vec2{lines.x1(id), lines.y1(id)} : Vec2{lines.x2(id), lines.y2(id)};
}

inline ChainEnd ChainFar(const LineGrouper& g, uint32_t original, int near) {
  const LineStore& lines = g.lines();
  const Vec2 start = LineEndPoint(lines, g.PieceAt(original, near), near);
  ChainEnd c;
  c.end = 1 - near;
  c.piece = g.PieceAt(original, c.end);
  c.point = LineEndPoint(lines, c.piece, c.end);
  const LineEndLinks& links = g.links();
  for (int k = 1; k < kMaxChainLines; ++k) {
    double best = Distance(c.point, start);
    uint32_t next_piece = LineEndLinks::kNone;
    int next_end = 0;
    for (uint32_t i = links.head(c.piece, c.end); i != LineEndLinks::kNone;
         i = links.link(i).next) {
      const auto& l = links.link(i);
      if (l.type != JunctionType::kCollinearity) continue;
      const int far = 1 - l.partner_end;
      const double d = Distance(LineEndPoint(lines, l.partner, far), start);
      if (d > best) {
        best = d;
        next_piece = l.partner;
        next_end = far;
      }
    }
    if (next_piece == LineEndLinks::kNone) break;
    c.piece = next_piece;
    c.end = next_end;
    c.point = LineEndPoint(lines, c.piece, c.end);
    c.lines = k + 1;
  }
  return c;
}

inline Vec2 EllipseAxis(const Ellipse& e) { return {std::cos(e.angle), std::sin(e.angle)}; }
// The vertex at the end of the major axis: 0 = LEFT (c - a u), 1 = RIGHT (c + a u).
inline Vec2 EllipseVertex(const Ellipse& e, int vertex) {
  const Vec2 u = EllipseAxis(e);
  return Vec2{e.cx, e.cy} + u * (vertex == 0 ? -e.a : e.a);
}
inline Vec2 EllipsePoint(const Ellipse& e, double t) {
  const Vec2 u = EllipseAxis(e), n{-u.y, u.x};
  return Vec2{e.cx, e.cy} + u * (e.a * std::cos(t)) + n * (e.b * std::sin(t));
}

// The nearest pixel coordinate, halves rounded up.
inline long RoundToPixel(double v) {
  // floor(v + 0.5) without the libm call (std::lround is a call, and this is the hot loop of
  // the edge-support tests).
  const double w = v + 0.5;
  const long i = static_cast<long>(w);
  return i - (w < static_cast<double>(i) ? 1 : 0);
}

// Is there an edgel within one pixel of p (the 3 x 3 pixels around it)?
inline bool EdgeNear(const uint8_t* edges, int width, int height, Vec2 p) {
  const long x = RoundToPixel(p.x), y = RoundToPixel(p.y);
  for (long yy = y - 1; yy <= y + 1; ++yy) {
    if (yy < 0 || yy >= height) continue;
    for (long xx = x - 1; xx <= x + 1; ++xx) {
      if (xx < 0 || xx >= width) continue;
      if (edges[yy * width + xx] != 0) return true;
    }
  }
  return false;
}

// Contrast polarity along a silhouette: a solid object on one background is darker (or
// lighter) than it all around, so the image gradient at its outline points the same way
// relative to the outward normal everywhere; an outline made of unrelated edges has no such
// rule. Count() adds the sign at the strongest edge pixel within 1 px of p (none: no vote).
struct Polarity {
  int inward = 0, outward = 0;
  void Count(const EdgeMapView& edges, Vec2 p, Vec2 normal) {
    if (edges.gx == nullptr) return;
    const long x = RoundToPixel(p.x), y = RoundToPixel(p.y);
    int best = 0;
    double dot = 0;
    for (long yy = y - 1; yy <= y + 1; ++yy) {
      if (yy < 0 || yy >= edges.height) continue;
      for (long xx = x - 1; xx <= x + 1; ++xx) {
        if (xx < 0 || xx >= edges.width) continue;
        const std::size_t i = static_cast<std::size_t>(yy) * edges.width + xx;
        if (edges.state[i] != kEdgePixelState) continue;
        const int gx = edges.gx[i], gy = edges.gy[i];
        const int m = gx * gx + gy * gy;
        if (m > best) {
          best = m;
          dot = gx * normal.x + gy * normal.y;
        }
      }
    }
    if (best == 0) return;
    (dot > 0 ? outward : inward) += 1;
  }
  // Samples along the segment a -> b (every pixel), normal `normal`.
  void CountSegment(const EdgeMapView& edges, Vec2 a, Vec2 b, Vec2 normal) {
    const int n = std::max(2, static_cast<int>(Distance(a, b)));
    for (int k = 1; k < n; ++k) Count(edges, a + (b - a) * (static_cast<double>(k) / n), normal);
  }
  int votes() const { return inward + outward; }
  // The share of the majority sign (1 without votes).
  double consistency() const {
    return votes() > 0 ? static_cast<double>(std::max(inward, outward)) / votes() : 1.0;
  }
};

// Axis-aligned bounding box of a hypothesis, for masking by overlap.
struct Box {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  void Add(Vec2 p) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  void Add(const Ellipse& e) {
    // The exact extent of a rotated ellipse.
    const double c = std::cos(e.angle), s = std::sin(e.angle);
    const double hx = std::sqrt(e.a * e.a * c * c + e.b * e.b * s * s);
    const double hy = std::sqrt(e.a * e.a * s * s + e.b * e.b * c * c);
    Add(Vec2{e.cx - hx, e.cy - hy});
    Add(Vec2{e.cx + hx, e.cy + hy});
  }
  double Area() const { return std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0); }
};
inline double BoxIoU(const Box& a, const Box& b) {
  const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (w <= 0 || h <= 0) return 0;
  const double inter = w * h;
  return inter / (a.Area() + b.Area() - inter);
}
// The share of a's area that lies in b.
inline double BoxInside(const Box& a, const Box& b) {
  const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (w <= 0 || h <= 0 || a.Area() <= 0) return 0;
  return w * h / a.Area();
}

// Masking by overlap, exact and redone over the whole store (cylinders and cones): in order
// of significance (ties: the older first), each hypothesis is masked by the first unmasked
// stronger one whose box overlaps its own by `overlap` (IoU) or more. `order` is scratch.
// Store: Size(), sig(Id), masked(Id), set_masked_by(Id, Id); box(Id) -> Box.
template <typename Id, typename Store, typename BoxOf>
void MaskByOverlap(Store& store, std::vector<uint32_t>& order, double overlap, BoxOf&& box) {
  const uint32_t n = store.Size();
  order.resize(n);
  for (uint32_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
    const float sx = store.sig(Id(x)), sy = store.sig(Id(y));
    return sx != sy ? sx > sy : x < y;
  });
  for (uint32_t r = 0; r < n; ++r) {
    const Id c(order[r]);
    store.set_masked_by(c, Id());
    const Box bc = box(c);
    for (uint32_t q = 0; q < r; ++q) {
      const Id s(order[q]);
      if (store.masked(s)) continue;
      if (BoxIoU(bc, box(s)) >= overlap) {
        store.set_masked_by(c, s);
        break;
      }
    }
  }
}

// Fraction of the pixels inside `poly` (convex, any orientation) shrunk by `shrink` toward its
// centroid that are edgels: a solid object's silhouette holds few edges inside, a chance
// configuration of lines spans the clutter between them.
inline double InteriorEdgeFraction(const uint8_t* edges, int width, int height,
                                   std::span<const Vec2> poly, double shrink) {
  if (poly.size() < 3) return 1.0;
  Vec2 c{0, 0};
  for (const Vec2& p : poly) c = c + p;
  c = c * (1.0 / static_cast<double>(poly.size()));
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Vec2& p : poly) {
    const Vec2 q = c + (p - c) * shrink;
    x0 = std::min(x0, q.x);
    y0 = std::min(y0, q.y);
    x1 = std::max(x1, q.x);
    y1 = std::max(y1, q.y);
  }
  // Orientation of the polygon, so that "inside" is the same side of every edge.
  double area2 = 0;
  for (std::size_t i = 0; i < poly.size(); ++i)
    area2 += Cross(poly[i], poly[(i + 1) % poly.size()]);
  const double sign = area2 >= 0 ? 1.0 : -1.0;
  long inside = 0, edge = 0;
  const long ya = std::max(0L, std::lround(std::ceil(y0))),
             yb = std::min<long>(height - 1, std::lround(std::floor(y1)));
  const long xa = std::max(0L, std::lround(std::ceil(x0))),
             xb = std::min<long>(width - 1, std::lround(std::floor(x1)));
  for (long y = ya; y <= yb; ++y) {
    for (long x = xa; x <= xb; ++x) {
      const Vec2 p{static_cast<double>(x), static_cast<double>(y)};
      bool in = true;
      for (std::size_t i = 0; i < poly.size() && in; ++i) {
        const Vec2 a = c + (poly[i] - c) * shrink;
        const Vec2 b = c + (poly[(i + 1) % poly.size()] - c) * shrink;
        if (sign * Cross(b - a, p - a) < 0) in = false;
      }
      if (!in) continue;
      ++inside;
      if (edges[y * width + x] != 0) ++edge;
    }
  }
  return inside > 0 ? static_cast<double>(edge) / static_cast<double>(inside) : 1.0;
}

}  // namespace gestalt
