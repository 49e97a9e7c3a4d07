#include "kernels/arcs.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kernels/check.h"
#include "kernels/fast_math.h"

namespace gestalt {
namespace {

// Relative size below which three points are taken as collinear: the doubled triangle area
// over the squared longest side (the sine of the angle at the far vertex, roughly).
constexpr double kMinCollinearity = 1e-9;

// SplitMix64 (Steele, Lea & Flood 2014): a tiny, fast, well-mixed generator whose whole
// state is one word, so a per-chain seed gives an independent stream.
struct SplitMix64 {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi] (both included); the modulo bias is below 2^-40 for our ranges.
  uint32_t Between(uint32_t lo, uint32_t hi) {
    return lo + static_cast<uint32_t>(Next() % (static_cast<uint64_t>(hi - lo) + 1));
  }
};

struct Range {
  uint32_t begin, end;  // edgels [begin, end)
  uint32_t size() const { return end - begin; }
};

// Edgels within `tol` of the circle, as a test on the squared distance from the centre.
struct RingTest {
  double cx, cy, lo2, hi2;
  RingTest(const Circle& c, double tol)
      : cx(c.cx),
        cy(c.cy),
        lo2(std::max(0.0, c.r - tol) * std::max(0.0, c.r - tol)),
        hi2((c.r + tol) * (c.r + tol)) {}
  bool operator()(float x, float y) const {
    const double dx = x - cx, dy = y - cy;
    const double d2 = dx * dx + dy * dy;
    return d2 >= lo2 && d2 <= hi2;
  }
};

// Checks that every edgel of [i, k] is on the ring, then extends i down to `l` and k up to
// `u` while the edgels stay on it. False (i, k untouched) when an edgel of [i, k] is off.
bool Extend(std::span<const float> xs, std::span<const float> ys, const RingTest& on, uint32_t l,
            uint32_t u, uint32_t& i, uint32_t& k) {
  for (uint32_t t = i; t <= k; ++t) {
    if (!on(xs[t], ys[t])) return false;
  }
  while (i > l && on(xs[i - 1], ys[i - 1])) --i;
  while (k < u && on(xs[k + 1], ys[k + 1])) ++k;
  return true;
}

}  // namespace

bool CircleThrough(double x1, double y1, double x2, double y2, double x3, double y3, Circle& out) {
  // Centre relative to point 1: solve 2 [b; c] . centre = |b|^2, |c|^2 with b = p2 - p1,
  // c = p3 - p1 (the perpendicular bisectors).
  const double bx = x2 - x1, by = y2 - y1, qx = x3 - x1, qy = y3 - y1;
  const double d = 2.0 * (bx * qy - by * qx);
  const double scale = std::max(
      {bx * bx + by * by, qx * qx + qy * qy, (x3 - x2) * (x3 - x2) + (y3 - y2) * (y3 - y2)});
  if (!(std::abs(d) > kMinCollinearity * scale) || !(scale > 0)) return false;
  const double b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
  const double ux = (qy * b2 - by * q2) / d;
  const double uy = (bx * q2 - qx * b2) / d;
  out.cx = x1 + ux;
  out.cy = y1 + uy;
  out.r = Hypot(ux, uy);
  return std::isfinite(out.r);
}

bool FitCircleKasa(std::span<const float> xs, std::span<const float> ys, Circle& out) {
  GESTALT_CHECK(xs.size() == ys.size());
  const std::size_t n = xs.size();
  if (n < 3) return false;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += xs[i];
    my += ys[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  // Centred coordinates u, v: the normal equations of |p|^2 = 2 c . p + k reduce to
  // [Suu Suv; Suv Svv] c = 0.5 [Suuu + Suvv; Suuv + Svvv] (Kasa 1976), and k = mean |p|^2.
  double suu = 0, suv = 0, svv = 0, suuu = 0, suvv = 0, suuv = 0, svvv = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = xs[i] - mx, v = ys[i] - my;
    const double uu = u * u, vv = v * v;
    suu += uu;
    suv += u * v;
    svv += vv;
    suuu += uu * u;
    suvv += u * vv;
    suuv += uu * v;
    svvv += vv * v;
  }
  const double det = suu * svv - suv * suv;
  if (!(det > 1e-12 * (suu + svv) * (suu + svv))) return false;
  const double ru = 0.5 * (suuu + suvv), rv = 0.5 * (suuv + svvv);
  const double cu = (ru * svv - rv * suv) / det;
  const double cv = (rv * suu - ru * suv) / det;
  out.cx = mx + cu;
  out.cy = my + cv;
  out.r = std::sqrt(cu * cu + cv * cv + (suu + svv) / static_cast<double>(n));
  return std::isfinite(out.r);
}

double ArcSagitta(const Circle& c, double x1, double y1, double x2, double y2, double xm,
                  double ym) {
  // The angle swept from the first point through the middle one to the last, each step the
  // shorter way round. On a nearly straight chain the middle edgel may fall on either side of
  // the chord (rounding, noise) while the circle bulges the other way: a test by sides would
  // then take the arc for the major one; the swept angle stays small.
  const auto wrap = [](double a) {
    while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
    while (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
    return a;
  };
  const double t1 = std::atan2(y1 - c.cy, x1 - c.cx);
  const double tm = std::atan2(ym - c.cy, xm - c.cx);
  const double t2 = std::atan2(y2 - c.cy, x2 - c.cx);
  const double span = std::abs(wrap(tm - t1) + wrap(t2 - tm));
  return c.r * (1.0 - std::cos(0.5 * span));
}

double SweptAngle(const Circle& c, std::span<const float> xs, std::span<const float> ys, uint32_t i,
                  uint32_t k) {
  constexpr int kSteps = 8;
  double swept = 0;
  double previous = std::atan2(ys[i] - c.cy, xs[i] - c.cx);
  for (int s = 1; s <= kSteps; ++s) {
    const uint32_t e = i + (k - i) * static_cast<uint32_t>(s) / kSteps;
    const double angle = std::atan2(ys[e] - c.cy, xs[e] - c.cx);
    double d = angle - previous;
    while (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
    while (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
    swept += d;
    previous = angle;
  }
  return swept;
}

int CutArcs(std::span<const float> xs, std::span<const float> ys, const ArcFitOptions& options,
            uint64_t seed, std::span<uint8_t> marks) {
  GESTALT_CHECK(xs.size() == ys.size() && marks.size() == xs.size());
  const uint32_t n = static_cast<uint32_t>(xs.size());
  const uint32_t min_edgels = static_cast<uint32_t>(std::max(3, options.min_edgels));
  if (n < min_edgels) return 0;
  const double tol = options.tolerance_px;
  SplitMix64 rng{seed};
  // Explicit stack; the smaller part is always processed first, so at most log2(n) ranges
  // wait at any time (each waiting range is at least as large as everything above it).
  constexpr int kStack = 64;
  Range stack[kStack];
  int top = 0;
  stack[top++] = {0, n};
  int arcs = 0;
  const auto push_parts = [&](Range a, Range b) {
    if (a.size() > b.size()) std::swap(a, b);
    // The larger below, so the smaller is popped first.
    if (b.size() >= min_edgels) stack[top++] = b;
    if (a.size() >= min_edgels) stack[top++] = a;
    GESTALT_CHECK(top <= kStack);
  };
  while (top > 0) {
    const Range r = stack[--top];
    const uint32_t l = r.begin, u = r.end - 1;
    uint32_t best_i = 0, best_k = 0, best_support = 0;
    Circle best{};
    for (int t = 0; t < options.trials; ++t) {
      uint32_t i = rng.Between(l, u), k = rng.Between(l, u);
      if (i > k) std::swap(i, k);
      if (k - i < 2) continue;
      const uint32_t j = (i + k) / 2;
      Circle c;
      if (!CircleThrough(xs[i], ys[i], xs[j], ys[j], xs[k], ys[k], c)) continue;
      if (!(c.r <= options.max_radius_px)) continue;
      if (!Extend(xs, ys, RingTest(c, tol), l, u, i, k)) continue;
      const uint32_t support = k - i + 1;
      if (support > best_support) {
        best_support = support;
        best_i = i;
        best_k = k;
        best = c;
        // An arc over the whole range cannot be beaten (a later trial must exceed it).
        if (support == r.size()) break;
      }
    }
    if (best_support < min_edgels) {
      // No trial found an arc: split at a random interior point (reference 2.4, step 6).
      const uint32_t s = rng.Between(l + 1, u);
      push_parts({l, s}, {s, r.end});
      continue;
    }
    // Least-squares refinement: refit to the arc's edgels and extend again if every one of
    // them stays within the tolerance of the refitted circle.
    Circle refit;
    const uint32_t count = best_k - best_i + 1;
    if (FitCircleKasa(xs.subspan(best_i, count), ys.subspan(best_i, count), refit) &&
        refit.r <= options.max_radius_px) {
      uint32_t i = best_i, k = best_k;
      if (Extend(xs, ys, RingTest(refit, tol), l, u, i, k)) {
        best_i = i;
        best_k = k;
        best = refit;
      }
    }
    const double span =
        std::min(2.0 * std::numbers::pi, std::abs(SweptAngle(best, xs, ys, best_i, best_k)));
    const double sagitta = best.r * (1.0 - std::cos(0.5 * span));
    if (best.r > options.min_radius_px && sagitta >= options.min_sagitta_px) {
      marks[best_i] |= kArcFirst;
      marks[best_k] |= kArcLast;
      ++arcs;
    }
    // Left and right of the arc (or of the straight piece, which no arc may cross either).
    push_parts({l, best_i}, {best_k + 1, r.end});
  }
  return arcs;
}

}  // namespace gestalt
