// Small 2-D geometry for the Gestalt principles above the junctions: points, cross products,
// segment intersection, convex hulls. Image coordinates (x right, y down), doubles.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/ids.h"
#include "engine/lines.h"

namespace gestalt {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
};

inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// sqrt, not std::hypot: hypot's overflow care costs 10x and coordinates are small.
inline double Norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline double Distance(Vec2 a, Vec2 b) { return Norm(a - b); }
inline Vec2 Normalized(Vec2 a) {
  const double n = Norm(a);
  return n > 1e-12 ? a * (1.0 / n) : Vec2{0, 0};
}
// Undirected angle between the directions of a and b, in [0, pi/2].
inline double UndirectedAngle(Vec2 a, Vec2 b) {
  const double c = std::abs(Dot(Normalized(a), Normalized(b)));
  return std::acos(std::min(1.0, c));
}

// Do the closed segments [a, b] and [c, d] properly cross (touching at an end point or
// overlapping collinearly does not count: neighbouring polygon edges share end points)?
inline bool SegmentsCross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// Convex hull (Andrew's monotone chain) of `p` into `h`, which must have room for 2 p.size()
// points; sorts `p` in place and returns the number of hull vertices (fewer than 3 points:
// all of them, sorted). Vertices with positive shoelace area in image coordinates (clockwise
// on screen), no repeated first vertex. Allocates nothing.
inline std::size_t ConvexHullInto(std::span<Vec2> p, std::span<Vec2> h) {
  std::sort(p.begin(), p.end(), [](Vec2 a, Vec2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  if (p.size() < 3) {
    std::copy(p.begin(), p.end(), h.begin());
    return p.size();
  }
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  return k - 1;  // counter-clockwise in (x, y) maths axes = positive shoelace area
}

// The convex hull as a new vector (see ConvexHullInto()).
inline std::vector<Vec2> ConvexHull(std::vector<Vec2> p) {
  std::vector<Vec2> h(2 * p.size());
  h.resize(ConvexHullInto(p, h));
  return h;
}

// Calls f(x, y) for every pixel of the 8-connected Bresenham segment from round(a) to round(b),
// both ends included.
template <typename F>
void ForEachSegmentPixel(Vec2 a, Vec2 b, F&& f) {
  int x0 = static_cast<int>(std::lround(a.x)), y0 = static_cast<int>(std::lround(a.y));
  const int x1 = static_cast<int>(std::lround(b.x)), y1 = static_cast<int>(std::lround(b.y));
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    f(x0, y0);
    if (x0 == x1 && y0 == y1) return;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

// Unit direction of a line from its end `end` (0 START, 1 END) along the line: the direction
// of an L-junction's arm away from the corner.
inline Vec2 ArmDirection(const LineStore& lines, uint32_t line, int end) {
  const LineId id(line);
  const Vec2 p1{lines.x1(id), lines.y1(id)}, p2{lines.x2(id), lines.y2(id)};
  return Normalized(end == 0 ? p2 - p1 : p1 - p2);
}

inline double PolygonArea(std::span<const Vec2> p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += Cross(p[i], p[(i + 1) % p.size()]);
  return a / 2;
}

// The area of the intersection of two convex polygons, in either orientation
// (Sutherland-Hodgman: `a` clipped by each edge of `b`; no allocation). kCapacity bounds the
// clipped polygon: a's vertices plus one per edge of b (more are dropped). 0 when either has
// fewer than 3 vertices.
template <std::size_t kCapacity>
double ConvexIntersectionArea(std::span<const Vec2> a, std::span<const Vec2> b) {
  if (a.size() < 3 || b.size() < 3 || a.size() > kCapacity) return 0;
  std::array<Vec2, kCapacity> buf[2];
  std::size_t n = a.size();
  std::copy(a.begin(), a.end(), buf[0].begin());
  const double orient = PolygonArea(b) >= 0 ? 1.0 : -1.0;  // inside: the side b turns to
  int cur = 0;
  for (std::size_t e = 0; e < b.size() && n > 0; ++e) {
    const Vec2 p = b[e], edge = b[(e + 1) % b.size()] - p;
    const auto& in = buf[cur];
    auto& out = buf[1 - cur];
    std::size_t m = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 u = in[k], v = in[(k + 1) % n];
      const double su = orient * Cross(edge, u - p), sv = orient * Cross(edge, v - p);
      if (su >= 0 && m < kCapacity) out[m++] = u;
      if ((su >= 0) != (sv >= 0) && m < kCapacity) out[m++] = u + (v - u) * (su / (su - sv));
    }
    n = m;
    cur = 1 - cur;
  }
  return n >= 3 ? std::abs(PolygonArea(std::span<const Vec2>(buf[cur].data(), n))) : 0.0;
}

}  // namespace gestalt
