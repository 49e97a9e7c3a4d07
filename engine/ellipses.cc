#include "engine/ellipses.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <optional>

#include "kernels/check.h"
#include "kernels/edges.h"
#include "kernels/fast_math.h"

namespace gestalt {
namespace {

// Reserved strip lines, proposals and line owners (EllipseFinder::Reserve).
constexpr std::size_t kStripRoom = 2500;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Grid cell of the arc start points, px: a few cells cover the largest junction gap.
constexpr float kCellPx = 32.0f;
// Angular bins of the coverage measure (2.8 degrees each).
constexpr int kCoverageBins = 128;
// Edgels per arc tested against a group's ellipse: first, quarter, middle, 3/4, last.
constexpr int kSamplesPerArc = 5;
// Below this gap (px) the chord between two arcs' ends is too short to have a direction.
constexpr float kMinDirectedGapPx = 2.0f;
// EllipseOptions::stroke_centres: the nearest a stroke's other edge can be (px). Non-maximum
// suppression keeps no two edge pixels next to each other across an edge, so two edges of a
// line, even one pixel wide, are at least 2 px apart.
constexpr double kStrokeMinWidthPx = 2.0;
// ... the other edge is looked for in steps of this (px) along the normal: whole pixels would
// skip a pixel along a diagonal normal.
constexpr double kStrokeProbeStepPx = 0.5;
// ... and its step (the gradient along the normal) must be within a factor 2 of this edge's. A
// line on a surface has the same grey on both sides, so its two edges step alike; a dark disc
// with a light halo on a mid-grey ground steps much more at its rim than at the halo's outer
// edge, and its rim is the disc's (tests/engine/ellipses_test.cc, HaloedDiscKeepsItsRim).
constexpr double kStrokeMinStepRatio = 0.5;

// An ellipse prepared for point tests.
struct EllipseFrame {
  double cx, cy, c, s, a, b, ia2, ib2;
  explicit EllipseFrame(const Ellipse& e)
      : cx(e.cx),
        cy(e.cy),
        c(std::cos(e.angle)),
        s(std::sin(e.angle)),
        a(e.a),
        b(e.b),
        ia2(1.0 / (e.a * e.a)),
        ib2(1.0 / (e.b * e.b)) {}
  void Local(double x, double y, double& u, double& v) const {
    const double dx = x - cx, dy = y - cy;
    u = c * dx + s * dy;
    v = -s * dx + c * dy;
  }
  // Reference 2.6: the algebraic distance divided by the gradient's norm (first-order
  // geometric distance). A point at the centre gets b.
  double Distance(double x, double y) const {
    double u, v;
    Local(x, y, u, v);
    const double f = u * u * ia2 + v * v * ib2 - 1.0;
    const double g = 2.0 * std::sqrt(u * u * ia2 * ia2 + v * v * ib2 * ib2);
    return g > 1e-12 ? std::abs(f) / g : b;
  }
  // Parametric angle t of the point's direction from the centre, in [0, 2 pi).
  double Param(double x, double y) const {
    double u, v;
    Local(x, y, u, v);
    double t = std::atan2(v / b, u / a);
    return t < 0 ? t + kTwoPi : t;
  }
};

// Fraction of kCoverageBins bins touched by the parametric intervals of the arcs.
struct Coverage {
  uint64_t bits[kCoverageBins / 64] = {};
  void Mark(double t0, double span) {
    if (span >= kTwoPi * (1.0 - 1.0 / kCoverageBins)) {
      for (uint64_t& w : bits) w = ~uint64_t{0};
      return;
    }
    const double bin = kTwoPi / kCoverageBins;
    const int first = static_cast<int>(t0 / bin);
    const int count = static_cast<int>(span / bin) + 1;
    for (int k = 0; k < count; ++k) {
      const int i = (first + k) % kCoverageBins;
      bits[i / 64] |= uint64_t{1} << (i % 64);
    }
  }
  float Fraction() const {
    int n = 0;
    for (uint64_t w : bits) n += std::popcount(w);
    return static_cast<float>(n) / kCoverageBins;
  }
};

double WrapPositive(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}

// Walks the perimeter of `e` (prepared as `f`) about every pixel of arc length, calling
// visit(x, y, nx, ny) with each point and the unit outward normal there.
template <typename Visit>
void WalkPerimeter(const Ellipse& e, const EllipseFrame& f, Visit&& visit) {
  for (double t = 0; t < kTwoPi;) {
    const double ct = std::cos(t), st = std::sin(t);
    const double x = e.cx + e.a * ct * f.c - e.b * st * f.s;
    const double y = e.cy + e.a * ct * f.s + e.b * st * f.c;
    const double lx = ct / e.a, ly = st / e.b;  // normal in the ellipse's frame
    double nx = lx * f.c - ly * f.s, ny = lx * f.s + ly * f.c;
    const double norm = Hypot(nx, ny);
    nx /= norm;
    ny /= norm;
    visit(x, y, nx, ny);
    t += 1.0 / Hypot(e.a * st, e.b * ct);
  }
}

// The gradient component along the unit normal (nx, ny) at pixel (px, py), when that pixel is
// an edge pixel whose gradient lies within the support angle of the normal (cos2_max: the
// angle's squared cosine); none off the image or otherwise.
std::optional<double> NormalStep(const EdgeMapView& edges, long px, long py, double nx, double ny,
                                 double cos2_max) {
  if (px < 0 || py < 0 || px >= edges.width || py >= edges.height) return std::nullopt;
  const std::size_t p = static_cast<std::size_t>(py) * static_cast<std::size_t>(edges.width) +
                        static_cast<std::size_t>(px);
  if (edges.state[p] != kEdgePixelState) return std::nullopt;
  const double gx = edges.edge_gx[p], gy = edges.edge_gy[p];
  const double dot = gx * nx + gy * ny;
  if (dot * dot < cos2_max * (gx * gx + gy * gy)) return std::nullopt;
  return dot;
}

// EllipseOptions::stroke_centres. The perimeter of `e` is sampled about every pixel; at each
// sample an edge pixel within the support tolerance whose gradient is normal to the ellipse
// is one edge of the curve, and an edge pixel of the opposite polarity and a similar step
// (kStrokeMinStepRatio), 2 px to `width` px from it along the normal on either side, is the
// stroke's other edge. When both are found along stroke_min_share of the samples, the result
// is the ellipse fitted to the midpoints between the two edge pixels (their centres projected
// on the normal), if it stays within reach of `e`.
std::optional<Ellipse> StrokeCentre(const Ellipse& e, const EdgeMapView& edges,
                                    const MomentFrame& frame, const EllipseOptions& options,
                                    double cos2_max) {
  const double width =
      std::min<double>(options.stroke_max_width_px, options.stroke_max_width_fraction * e.b);
  if (width < kStrokeMinWidthPx) return std::nullopt;
  const EllipseFrame f(e);
  // The edge pixel at (x, y), if any, whose gradient is within the support angle of the
  // normal n: its polarity (+1 when the gradient points along n, -1 against it, 0 for none),
  // the gradient's component along n, and its centre's offset from (ox, oy) along n.
  struct Probe {
    int sign = 0;
    double step = 0, offset = 0;
  };
  const auto probe = [&](double x, double y, double ox, double oy, double nx, double ny) {
    Probe r;
    const long px = std::lround(x), py = std::lround(y);
    const std::optional<double> dot = NormalStep(edges, px, py, nx, ny, cos2_max);
    if (!dot) return r;
    r.sign = *dot > 0 ? 1 : -1;
    r.step = std::abs(*dot);
    r.offset = (static_cast<double>(px) - ox) * nx + (static_cast<double>(py) - oy) * ny;
    return r;
  };
  ConicMoments moments;
  int samples = 0, strokes = 0;
  WalkPerimeter(e, f, [&](double x, double y, double nx, double ny) {
    ++samples;
    // This curve's edge: the nearest of the offsets 0, +1, -1 (x the support tolerance).
    Probe own;
    double r0 = 0;
    for (const double o : {0.0, 1.0, -1.0}) {
      r0 = o * options.support_tolerance_px;
      own = probe(x + r0 * nx, y + r0 * ny, x, y, nx, ny);
      if (own.sign != 0) break;
    }
    if (own.sign == 0) return;
    // The other edge: the nearest of opposite polarity and a similar step, on either side.
    for (double d = kStrokeMinWidthPx; d <= width; d += kStrokeProbeStepPx) {
      for (const double side : {1.0, -1.0}) {
        const double r = r0 + side * d;
        const Probe p = probe(x + r * nx, y + r * ny, x, y, nx, ny);
        if (p.sign == -own.sign &&
            std::min(p.step, own.step) >= kStrokeMinStepRatio * std::max(p.step, own.step)) {
          const double m = 0.5 * (own.offset + p.offset);
          moments.Add(frame, x + m * nx, y + m * ny);
          ++strokes;
          return;
        }
      }
    }
  });
  if (samples == 0 ||
      static_cast<double>(strokes) < options.stroke_min_share * static_cast<double>(samples)) {
    return std::nullopt;
  }
  Ellipse centre;
  if (!FitEllipseMoments(moments, frame, centre)) return std::nullopt;
  // Along the normal the centre line lies half a stroke from either edge. Where a flat ellipse
  // curves most, the offset curve of an edge is no ellipse, and the fit's axes move by more: a
  // 2-px ring at 1 : 5 has edges whose a differ by 5.5 px, so the centre line's a lies 2.75 px
  // from each. `reach` (the stroke width plus the support tolerance, 5 px at most) bounds
  // that; a refit farther off is not this stroke's.
  const double reach = width + options.support_tolerance_px;
  if (Hypot(centre.cx - e.cx, centre.cy - e.cy) > reach || std::abs(centre.a - e.a) > reach ||
      std::abs(centre.b - e.b) > reach) {
    return std::nullopt;
  }
  return centre;
}

}  // namespace

EllipseAcceptance AcceptEllipse(float support, float coverage, int supported_px, bool strip,
                                const EllipseOptions& o) {
  const double px = static_cast<double>(supported_px);
  EllipseAcceptance a;
  a.whole = (support >= o.min_support && coverage >= o.min_coverage) ||
            (support >= o.edge_confirmed_support && coverage >= o.edge_confirmed_coverage &&
             px >= o.min_partial_supported_px);
  a.partial =
      support >= o.min_partial && coverage >= o.min_partial && px >= o.min_partial_supported_px;
  a.cap = o.cap_partial > 0 && support >= o.cap_partial && coverage >= o.cap_partial &&
          px >= (strip ? o.strip_cap_supported_px : o.cap_partial_supported_px);
  return a;
}

// ---------------------------------------------------------------------------------------------
// EllipseStore

void EllipseStore::Clear() {
  ellipse_.clear();
  support_.clear();
  coverage_.clear();
  score_.clear();
  rms_.clear();
  masked_by_.clear();
  cap_only_.clear();
  arc_begin_.assign(1, 0);
  arcs_.clear();
}

void EllipseStore::Reserve(std::size_t ellipses, std::size_t arcs) {
  ellipse_.reserve(ellipses);
  support_.reserve(ellipses);
  coverage_.reserve(ellipses);
  score_.reserve(ellipses);
  rms_.reserve(ellipses);
  masked_by_.reserve(ellipses);
  cap_only_.reserve(ellipses);
  arc_begin_.reserve(ellipses + 1);
  arcs_.reserve(arcs);
}

EllipseId EllipseStore::Append(const Ellipse& e, float support, float coverage, float score,
                               float rms, std::span<const ArcId> arcs) {
  const EllipseId id(Size());
  ellipse_.push_back(e);
  support_.push_back(support);
  coverage_.push_back(coverage);
  score_.push_back(score);
  rms_.push_back(rms);
  masked_by_.emplace_back();
  cap_only_.push_back(0);
  arcs_.insert(arcs_.end(), arcs.begin(), arcs.end());
  arc_begin_.push_back(static_cast<uint32_t>(arcs_.size()));
  return id;
}

// ---------------------------------------------------------------------------------------------
// EllipseFinder

void EllipseFinder::Reserve(std::size_t arcs) {
  links_.reserve(arcs * 8);
  in_links_.reserve(arcs * 8);
  out_begin_.reserve(arcs + 1);
  in_begin_.reserve(arcs + 1);
  order_.reserve(arcs);
  explained_.reserve(arcs);
  owner_.reserve(arcs);
  cell_arcs_.reserve(arcs);
  candidates_.reserve(arcs);
  candidate_arcs_.reserve(arcs * 2);
  rank_.reserve(arcs);
  group_.reserve(64);
  // The strips' lines, proposals and line owners follow the lines, not the arcs: room for
  // about twice the most lines of a rendered clutter frame (1219, GestaltCapacity) and as many
  // proposals.
  strip_lines_.reserve(kStripRoom);
  strip_proposals_.reserve(kStripRoom);
  line_owner_.reserve(kStripRoom);
}

void EllipseFinder::FindStrips(const LineStore& lines, float line_tolerance_px,
                               const EllipseOptions& options) {
  strip_proposals_.clear();
  strip_lines_.clear();
  // The longest rim worth pairing: a strip of the widest kind that is not flatter than
  // min_axis_ratio.
  const float max_line =
      options.strip_max_width_px / std::max(1e-3f, options.min_axis_ratio) + 1.0f;
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const LineId l(i);
    const float len = lines.length(l);
    if (len < options.strip_min_line_px || len > max_line) continue;
    strip_lines_.push_back(
        {0.5f * (lines.x1(l) + lines.x2(l)), 0.5f * (lines.y1(l) + lines.y2(l)), i});
  }
  std::sort(strip_lines_.begin(), strip_lines_.end(), [](const StripLine& l, const StripLine& r) {
    return l.mx != r.mx ? l.mx < r.mx : l.line < r.line;
  });
  const double sin_max = std::sin(options.strip_max_angle);
  // Two rims' middles are at most half the longer line plus the width apart.
  const float reach = 0.5f * max_line + options.strip_max_width_px;
  for (std::size_t i = 0; i < strip_lines_.size(); ++i) {
    const StripLine& p = strip_lines_[i];
    const LineId lp(p.line);
    const double px = lines.x2(lp) - lines.x1(lp), py = lines.y2(lp) - lines.y1(lp);
    const double plen = Hypot(px, py);
    for (std::size_t j = i + 1; j < strip_lines_.size() && strip_lines_[j].mx - p.mx <= reach;
         ++j) {
      const StripLine& q = strip_lines_[j];
      if (std::abs(q.my - p.my) > reach) continue;
      const LineId lq(q.line);
      double qx = lines.x2(lq) - lines.x1(lq), qy = lines.y2(lq) - lines.y1(lq);
      const double qlen = Hypot(qx, qy);
      if (std::abs(px * qy - py * qx) > sin_max * plen * qlen) continue;
      if (px * qx + py * qy < 0) {
        qx = -qx;
        qy = -qy;
      }
      // Mean direction (u) and its normal (n).
      double ux = px / plen + qx / qlen, uy = py / plen + qy / qlen;
      const double un = Hypot(ux, uy);
      ux /= un;
      uy /= un;
      const double nx = -uy, ny = ux;
      const double d = (q.mx - p.mx) * nx + (q.my - p.my) * ny;
      const double width = std::abs(d);
      if (width < options.strip_min_width_px || width > options.strip_max_width_px) continue;
      // Extents along u, from p's middle.
      const auto along = [&](float x, float y) { return (x - p.mx) * ux + (y - p.my) * uy; };
      const double p0 = along(lines.x1(lp), lines.y1(lp)), p1 = along(lines.x2(lp), lines.y2(lp));
      const double q0 = along(lines.x1(lq), lines.y1(lq)), q1 = along(lines.x2(lq), lines.y2(lq));
      const double plo = std::min(p0, p1), phi = std::max(p0, p1);
      const double qlo = std::min(q0, q1), qhi = std::max(q0, q1);
      const double overlap = std::min(phi, qhi) - std::max(plo, qlo);
      if (overlap < options.strip_min_overlap * std::min(phi - plo, qhi - qlo)) continue;
      const double lo = std::min(plo, qlo), hi = std::max(phi, qhi);
      // A rim y = b sqrt(1 - x^2 / a^2) stays within t of its top tangent for
      // |x| <= a sqrt(1 - (1 - t / b)^2): the line splitter's tolerance t bounds how far a line
      // follows the rim toward the vertices, so the lines' half extent h gives a.
      const double b = 0.5 * width;
      const double t = std::min<double>(line_tolerance_px, b);
      const double reach_fraction = std::sqrt(1.0 - (1.0 - t / b) * (1.0 - t / b));
      const double h = 0.5 * (hi - lo);
      const double a = h / std::max(1e-3, reach_fraction);
      if (a < b) continue;
      const double mid = 0.5 * (lo + hi);
      Ellipse e;
      e.cx = p.mx + mid * ux + 0.5 * d * nx;
      e.cy = p.my + mid * uy + 0.5 * d * ny;
      e.a = a;
      e.b = b;
      double angle = std::atan2(uy, ux);
      if (angle < 0) angle += std::numbers::pi;
      if (angle >= std::numbers::pi) angle -= std::numbers::pi;
      e.angle = angle;
      strip_proposals_.push_back({e, std::min(p.line, q.line), std::max(p.line, q.line)});
    }
  }
}

void EllipseFinder::FindLinks(const ArcStore& arcs, const EdgeMapView& edges,
                              const EllipseOptions& options) {
  const uint32_t n = arcs.Size();
  // Grid of start points, counting sort into CSR.
  const int gw =
      std::max(1, static_cast<int>(std::ceil(static_cast<float>(edges.width) / kCellPx)));
  const int gh =
      std::max(1, static_cast<int>(std::ceil(static_cast<float>(edges.height) / kCellPx)));
  const auto cell_of = [&](float x, float y) {
    const int cx = std::clamp(static_cast<int>(x / kCellPx), 0, gw - 1);
    const int cy = std::clamp(static_cast<int>(y / kCellPx), 0, gh - 1);
    return cy * gw + cx;
  };
  cell_begin_.assign(static_cast<std::size_t>(gw * gh) + 1, 0);
  for (uint32_t i = 0; i < n; ++i) {
    const ArcGeometry& g = arcs.geometry(ArcId(i));
    ++cell_begin_[static_cast<std::size_t>(cell_of(g.sx, g.sy)) + 1];
  }
  for (std::size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  cell_arcs_.resize(n);
  {
    // Fill using the begin offsets as cursors, then restore them.
    for (uint32_t i = 0; i < n; ++i) {
      const ArcGeometry& g = arcs.geometry(ArcId(i));
      cell_arcs_[cell_begin_[static_cast<std::size_t>(cell_of(g.sx, g.sy))]++] = i;
    }
    for (std::size_t c = cell_begin_.size() - 1; c > 0; --c) cell_begin_[c] = cell_begin_[c - 1];
    cell_begin_[0] = 0;
  }

  const float min_turn = -options.max_link_backturn, max_turn = options.max_link_turn;
  const float slack = std::sin(options.max_link_backturn);
  const auto reach = [&](uint32_t i) {
    const ArcGeometry& g = arcs.geometry(ArcId(i));
    return std::min(g.r, g.r * g.span);
  };
  links_.clear();
  for (uint32_t a = 0; a < n; ++a) {
    const ArcGeometry& ga = arcs.geometry(ArcId(a));
    const float reach_a = reach(a);
    const float query = std::clamp(std::max(reach_a, options.min_link_gap_px),
                                   options.min_link_gap_px, options.max_link_gap_px);
    const int x0 = std::max(0, static_cast<int>((ga.ex - query) / kCellPx));
    const int x1 = std::min(gw - 1, static_cast<int>((ga.ex + query) / kCellPx));
    const int y0 = std::max(0, static_cast<int>((ga.ey - query) / kCellPx));
    const int y1 = std::min(gh - 1, static_cast<int>((ga.ey + query) / kCellPx));
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        const std::size_t cell = static_cast<std::size_t>(cy * gw + cx);
        for (uint32_t k = cell_begin_[cell]; k < cell_begin_[cell + 1]; ++k) {
          const uint32_t b = cell_arcs_[k];
          if (b == a) continue;
          const ArcGeometry& gb = arcs.geometry(ArcId(b));
          const float range = std::clamp(std::max(reach_a, reach(b)), options.min_link_gap_px,
                                         options.max_link_gap_px);
          const float vx = gb.sx - ga.ex, vy = gb.sy - ga.ey;
          const float gap = Hypot(vx, vy);
          if (gap > range) continue;
          // Turn of the tangent from a's end to b's start, positive in the arcs' own sense.
          const float turn =
              std::atan2(ga.etx * gb.sty - ga.ety * gb.stx, ga.etx * gb.stx + ga.ety * gb.sty);
          if (turn < min_turn || turn > max_turn) continue;
          if (gap > kMinDirectedGapPx) {
            const float ux = vx / gap, uy = vy / gap;
            // b does not lie behind a, nor a ahead of b (at a vertex of a flat ellipse the chord
            // runs across the tangents, so "sideways" must pass), and the chord turns the same
            // way as the arcs: from a's tangent toward the chord, from the chord toward b's.
            if (ga.etx * ux + ga.ety * uy < -slack || gb.stx * ux + gb.sty * uy < -slack) continue;
            if (ga.etx * uy - ga.ety * ux < -slack || ux * gb.sty - uy * gb.stx < -slack) continue;
          }
          links_.push_back({a, b, gap / range});
        }
      }
    }
  }
  // Best first per arc end; keep links_per_end of each arc's outgoing and incoming links.
  const auto by_from = [](const Link& l, const Link& r) {
    return l.from != r.from ? l.from < r.from : (l.cost != r.cost ? l.cost < r.cost : l.to < r.to);
  };
  std::sort(links_.begin(), links_.end(), by_from);
  const std::size_t per_end = static_cast<std::size_t>(std::max(1, options.links_per_end));
  {
    std::size_t out = 0, run = 0;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      run = (i > 0 && links_[i].from == links_[i - 1].from) ? run + 1 : 0;
      if (run < per_end) links_[out++] = links_[i];
    }
    links_.resize(out);
  }
  in_links_.assign(links_.begin(), links_.end());
  std::sort(in_links_.begin(), in_links_.end(), [](const Link& l, const Link& r) {
    return l.to != r.to ? l.to < r.to : (l.cost != r.cost ? l.cost < r.cost : l.from < r.from);
  });
  {
    std::size_t out = 0, run = 0;
    for (std::size_t i = 0; i < in_links_.size(); ++i) {
      run = (i > 0 && in_links_[i].to == in_links_[i - 1].to) ? run + 1 : 0;
      if (run < per_end) in_links_[out++] = in_links_[i];
    }
    in_links_.resize(out);
  }
  out_begin_.assign(n + 1, 0);
  in_begin_.assign(n + 1, 0);
  for (const Link& l : links_) ++out_begin_[l.from + 1];
  for (const Link& l : in_links_) ++in_begin_[l.to + 1];
  for (uint32_t i = 0; i < n; ++i) {
    out_begin_[i + 1] += out_begin_[i];
    in_begin_[i + 1] += in_begin_[i];
  }
  summary_.arc_junctions = static_cast<uint32_t>(links_.size());
}

void EllipseFinder::Run(const EdgeSegmentStore& segments, const ArcStore& arcs,
                        const LineStore& lines, const EdgeMapView& edges, float noise_px,
                        float line_tolerance_px, const EllipseOptions& options, EllipseStore& out) {
  out.Clear();
  summary_ = EllipseSummary{};
  candidates_.clear();
  candidate_arcs_.clear();
  strip_proposals_.clear();
  const uint32_t n = arcs.Size();
  if (options.strips) FindStrips(lines, line_tolerance_px, options);
  if (n == 0 && strip_proposals_.empty()) return;
  FindLinks(arcs, edges, options);
  summary_.noise_px = std::max(options.min_noise_px, noise_px);
  const float max_rms = options.max_rms_noise * summary_.noise_px;

  const auto xs = segments.x();
  const auto ys = segments.y();
  const MomentFrame frame{0.5 * edges.width, 0.5 * edges.height,
                          2.0 / std::max(1, std::max(edges.width, edges.height))};
  const double max_axis = 2.0 * std::max(edges.width, edges.height);
  const double tolerance = options.group_tolerance_px;

  // Does every arc of the group lie on `e`, curving toward its centre?
  const auto arc_on = [&](ArcId a, const EllipseFrame& f) {
    const uint32_t first = arcs.first_edgel(a), count = arcs.edgel_count(a);
    for (int k = 0; k < kSamplesPerArc; ++k) {
      const uint32_t i = first + (count - 1) * static_cast<uint32_t>(k) / (kSamplesPerArc - 1);
      if (f.Distance(xs[i], ys[i]) > tolerance) return false;
    }
    const ArcGeometry& g = arcs.geometry(a);
    const uint32_t mid = first + (count - 1) / 2;
    const double mx = xs[mid], my = ys[mid];
    return (g.cx - mx) * (f.cx - mx) + (g.cy - my) * (f.cy - my) > 0;
  };
  const auto fit = [&](const ConicMoments& m, Ellipse& e) {
    if (!FitEllipseMoments(m, frame, e)) return false;
    return e.b >= 0.5 * options.min_semi_minor_px && e.a <= max_axis;
  };

  order_.resize(n);
  for (uint32_t i = 0; i < n; ++i) order_[i] = i;
  std::sort(order_.begin(), order_.end(), [&](uint32_t l, uint32_t r) {
    const uint32_t nl = arcs.edgel_count(ArcId(l)), nr = arcs.edgel_count(ArcId(r));
    return nl != nr ? nl > nr : l < r;
  });
  explained_.assign(n, 0);

  const double cos_max = std::cos(options.support_max_angle);
  const double cos2_max = cos_max * cos_max;
  const auto is_supported = [&](double x, double y, double nx, double ny) {
    for (const double o : {0.0, 1.0, -1.0}) {
      const long px = std::lround(x + o * options.support_tolerance_px * nx);
      const long py = std::lround(y + o * options.support_tolerance_px * ny);
      if (NormalStep(edges, px, py, nx, ny, cos2_max)) return true;
    }
    return false;
  };

  // Validation of group `group` with ellipse e (reference 2.6 and the tests above).
  struct Verdict {
    float covered = 0, rms = 0, support = 0;
    int supported = 0;
    bool whole = false, partial = false;
  };
  const bool caps = options.cap_partial > 0;
  const float edge_confirmed =
      options.edge_confirmed_support <= 1 ? options.edge_confirmed_coverage : 1.0f;
  const float least_coverage =
      caps ? std::min(
                 {options.min_coverage, options.min_partial, options.cap_partial, edge_confirmed})
           : std::min({options.min_coverage, options.min_partial, edge_confirmed});
  // The axis test, first in both validations below (before their coverage and RMS work).
  const auto axes_ok = [&](const Ellipse& e) {
    return e.b >= options.min_semi_minor_px && e.b >= options.min_axis_ratio * e.a;
  };
  // Ramanujan's first approximation of the perimeter (reference 2.6 uses the coarser
  // pi (1.5 (a + b) - sqrt(a b))) against min_perimeter_px.
  const auto large_enough = [&](const Ellipse& e) {
    const double perimeter =
        std::numbers::pi * (3.0 * (e.a + e.b) - std::sqrt((3.0 * e.a + e.b) * (e.a + 3.0 * e.b)));
    return perimeter >= options.min_perimeter_px;
  };
  // The tests shared by arc groups and strips that pass axes_ok: perimeter (unless `strip`),
  // the RMS distance `rms` of the evidence's edgels, support on the edge map.
  const auto judge = [&](const Ellipse& e, float covered, float rms, bool strip, Verdict& v) {
    // A strip's a comes from its lines' extent (FindStrips), so the share of the ellipse they
    // cover is fixed by construction (2/3 at b = 2 px) and tells nothing: it is reported but
    // not tested, and the strip stands on its support alone.
    const float tested = strip ? 1.0f : covered;
    // Nor is a strip's ellipse fitted to its lines' edgels: a line leaves the rim by up to the
    // split tolerance toward its ends, an RMS distance of up to tolerance / sqrt(3) whatever
    // the edgel noise.
    const float rms_limit =
        strip ? std::max(max_rms, line_tolerance_px / std::sqrt(3.0f)) : max_rms;
    if (tested < least_coverage || rms > rms_limit) return false;
    if (!strip && !large_enough(e)) return false;
    const EllipseFrame f(e);
    // Support: the perimeter sampled about every pixel of arc length.
    int samples = 0, supported = 0;
    WalkPerimeter(e, f, [&](double x, double y, double nx, double ny) {
      ++samples;
      supported += is_supported(x, y, nx, ny) ? 1 : 0;
    });
    const float support =
        samples > 0 ? static_cast<float>(supported) / static_cast<float>(samples) : 0.0f;
    const EllipseAcceptance accepted = AcceptEllipse(support, tested, supported, strip, options);
    if (!accepted.whole && !accepted.partial && !accepted.cap) return false;
    v = {covered, rms, support, supported, accepted.whole, accepted.partial};
    return true;
  };
  // Validation of group `group` with ellipse e (reference 2.6 and the tests above).
  const auto validate = [&](const Ellipse& e, std::span<const ArcId> group, Verdict& v) {
    if (!axes_ok(e)) return false;
    const EllipseFrame f(e);
    Coverage coverage;
    for (const ArcId a : group) {
      const ArcGeometry& g = arcs.geometry(a);
      const double t0 = f.Param(g.sx, g.sy), t1 = f.Param(g.ex, g.ey);
      coverage.Mark(t0, g.span >= kTwoPi - 1e-3 ? kTwoPi : WrapPositive(t1 - t0));
    }
    const float covered = coverage.Fraction();
    if (covered < least_coverage) return false;
    // judge() tests the perimeter too; first here, it spares the edgel loop below.
    if (!large_enough(e)) return false;
    // Root mean square distance of the group's edgels from the ellipse.
    double sum2 = 0;
    uint32_t count = 0;
    for (const ArcId a : group) {
      for (uint32_t i = arcs.first_edgel(a); i <= arcs.last_edgel(a); ++i) {
        const double d = f.Distance(xs[i], ys[i]);
        sum2 += d * d;
      }
      count += arcs.edgel_count(a);
    }
    const float rms = static_cast<float>(std::sqrt(sum2 / std::max(1u, count)));
    return judge(e, covered, rms, false, v);
  };
  // Validation of a strip: its two lines cover the ellipse from end point to end point (the
  // shorter way round) and their edgels give the RMS distance.
  const auto validate_strip = [&](const StripProposal& p, Verdict& v) {
    const Ellipse& e = p.e;
    if (!axes_ok(e)) return false;
    const EllipseFrame f(e);
    Coverage coverage;
    double sum2 = 0;
    uint32_t count = 0;
    for (const uint32_t line : {p.line1, p.line2}) {
      const LineId l(line);
      double t0 = f.Param(lines.x1(l), lines.y1(l));
      double span = WrapPositive(f.Param(lines.x2(l), lines.y2(l)) - t0);
      if (span > std::numbers::pi) {
        t0 = WrapPositive(t0 + span);
        span = kTwoPi - span;
      }
      coverage.Mark(t0, span);
      for (uint32_t i = lines.first_edgel(l); i <= lines.last_edgel(l); ++i) {
        const double d = f.Distance(xs[i], ys[i]);
        sum2 += d * d;
      }
      count += lines.edgel_count(l);
    }
    const float rms = static_cast<float>(std::sqrt(sum2 / std::max(1u, count)));
    return judge(e, coverage.Fraction(), rms, true, v);
  };

  for (const uint32_t seed : order_) {
    if (explained_[seed]) continue;
    ++summary_.groups;
    // Greedy growth at both ends of the chain group_[0] -> ... -> group_.back().
    group_.clear();
    group_.push_back(ArcId(seed));
    ConicMoments moments = arcs.moments(ArcId(seed));
    Ellipse current{};
    bool have_fit = fit(moments, current) && arc_on(ArcId(seed), EllipseFrame(current));
    const bool seed_ok = have_fit;
    const Ellipse seed_fit = current;
    bool closed = false;
    while (!closed && group_.size() < static_cast<std::size_t>(options.max_group_arcs)) {
      // Candidates from both ends, best link first.
      struct Option {
        uint32_t arc;
        float cost;
        bool at_head;
      };
      Option opts[64];
      int count = 0;
      const uint32_t head = group_.back().value, tail = group_.front().value;
      for (uint32_t k = out_begin_[head]; k < out_begin_[head + 1] && count < 64; ++k) {
        opts[count++] = {links_[k].to, links_[k].cost, true};
      }
      for (uint32_t k = in_begin_[tail]; k < in_begin_[tail + 1] && count < 64; ++k) {
        opts[count++] = {in_links_[k].from, in_links_[k].cost, false};
      }
      std::sort(opts, opts + count, [](const Option& l, const Option& r) {
        return l.cost != r.cost ? l.cost < r.cost : l.arc < r.arc;
      });
      bool grown = false;
      for (int k = 0; k < count && !grown; ++k) {
        const uint32_t c = opts[k].arc;
        if ((opts[k].at_head && c == tail) || (!opts[k].at_head && c == head)) {
          if (group_.size() > 1 && have_fit) closed = true;  // the chain closes on itself
          continue;
        }
        if (std::find(group_.begin(), group_.end(), ArcId(c)) != group_.end()) continue;
        ConicMoments trial = moments;
        trial.Add(arcs.moments(ArcId(c)));
        Ellipse e;
        if (!fit(trial, e)) continue;
        const EllipseFrame f(e);
        if (!arc_on(ArcId(c), f)) continue;
        bool all = true;
        for (const ArcId g : group_) all = all && arc_on(g, f);
        if (!all) continue;
        if (opts[k].at_head) {
          group_.push_back(ArcId(c));
        } else {
          group_.insert(group_.begin(), ArcId(c));
        }
        moments = trial;
        current = e;
        have_fit = true;
        grown = true;
      }
      if (!grown) break;
    }
    if (!have_fit) continue;
    Verdict v;
    bool fallback = false;
    if (!validate(current, group_, v)) {
      // Greedy growth can take in an arc of a neighbouring curve that still passes the group
      // tolerance but spoils the fit (a drum's near cap and its far rim): the seed arc alone
      // then is tried as a cap candidate (never reported, so the reported ellipses stay as
      // the reference's growth makes them).
      if (!caps || !options.cap_seed_retry || group_.size() < 2 || !seed_ok) continue;
      group_.assign(1, ArcId(seed));
      current = seed_fit;
      if (!validate(current, group_, v)) continue;
      fallback = true;
    }
    // A thin ring's centre line (EllipseOptions::stroke_centres), for cap candidates too. It
    // keeps the edge fit's support and rank, and must pass the size tests the edge fit passed.
    if (options.stroke_centres) {
      const std::optional<Ellipse> centre = StrokeCentre(current, edges, frame, options, cos2_max);
      if (centre && axes_ok(*centre) && large_enough(*centre)) current = *centre;
    }
    const bool cap_only = fallback || (!v.whole && !v.partial);
    const float score = static_cast<float>(v.supported) * v.support;
    candidates_.push_back({current, v.support, v.covered, score, v.rms,
                           static_cast<uint32_t>(candidate_arcs_.size()),
                           static_cast<uint32_t>(group_.size()), cap_only, kNoLine, kNoLine});
    candidate_arcs_.insert(candidate_arcs_.end(), group_.begin(), group_.end());
    // A cap candidate explains no arc: the groups grown from its arcs are grown as before.
    if (!cap_only) {
      for (const ArcId a : group_) explained_[a.value] = 1;
    }
  }
  for (const StripProposal& p : strip_proposals_) {
    Verdict v;
    if (!validate_strip(p, v)) continue;
    const float score = static_cast<float>(v.supported) * v.support;
    candidates_.push_back({p.e, v.support, v.covered, score, v.rms,
                           static_cast<uint32_t>(candidate_arcs_.size()), 0,
                           !options.strips_reported || (!v.whole && !v.partial), p.line1, p.line2});
    ++summary_.strips;
  }
  summary_.candidates = static_cast<uint32_t>(candidates_.size());

  // Ranking and masking (reference 2.6, with the mask pointing at the better owner).
  rank_.resize(candidates_.size());
  for (uint32_t i = 0; i < rank_.size(); ++i) rank_[i] = i;
  // Cap candidates after every reported ellipse, so that they mask none of them.
  std::sort(rank_.begin(), rank_.end(), [&](uint32_t l, uint32_t r) {
    const Candidate &cl = candidates_[l], &cr = candidates_[r];
    if (cl.cap_only != cr.cap_only) return cr.cap_only;
    return cl.score != cr.score ? cl.score > cr.score : l < r;
  });
  owner_.assign(n, EllipseId::kInvalid);
  line_owner_.assign(options.strips ? lines.Size() : 0, EllipseId::kInvalid);
  const auto inside = [](const Ellipse& e, double x, double y) {
    const EllipseFrame f(e);
    double u, v;
    f.Local(x, y, u, v);
    return u * u * f.ia2 + v * v * f.ib2 <= 1.0;
  };
  for (const uint32_t c : rank_) {
    const Candidate& cand = candidates_[c];
    const std::span<const ArcId> group(candidate_arcs_.data() + cand.arc_begin, cand.arc_count);
    const EllipseId id =
        out.Append(cand.e, cand.support, cand.coverage, cand.score, cand.rms, group);
    out.set_cap_only(id, cand.cap_only);
    const bool strip = cand.line1 != kNoLine;
    EllipseId by;
    for (const ArcId a : group) {
      if (owner_[a.value] != EllipseId::kInvalid) {
        by = EllipseId(owner_[a.value]);
        break;
      }
    }
    if (strip) {
      for (const uint32_t line : {cand.line1, cand.line2}) {
        if (!by.valid() && line_owner_[line] != EllipseId::kInvalid)
          by = EllipseId(line_owner_[line]);
      }
    }
    if (!by.valid()) {
      for (uint32_t k = 0; k < id.value && !by.valid(); ++k) {
        const EllipseId other(k);
        if (out.masked_by(other).valid()) continue;
        const Ellipse& o = out.ellipse(other);
        const double limit = options.duplicate_fraction * std::min(o.b, cand.e.b);
        if (Hypot(o.cx - cand.e.cx, o.cy - cand.e.cy) <= limit &&
            std::abs(o.a - cand.e.a) <= limit && std::abs(o.b - cand.e.b) <= limit) {
          by = other;
        }
        // A strip and another ellipse, each holding the other's centre, are one cap found
        // twice (the duplicate test above is too fine for a strip's coarser a).
        const bool other_strip = out.strip(other);
        if ((strip || other_strip) && inside(o, cand.e.cx, cand.e.cy) &&
            inside(cand.e, o.cx, o.cy)) {
          by = other;
        }
      }
    }
    if (by.valid()) {
      out.set_masked_by(id, by);
      continue;
    }
    ++(cand.cap_only ? summary_.caps : summary_.ellipses);
    for (const ArcId a : group) owner_[a.value] = id.value;
    if (strip) line_owner_[cand.line1] = line_owner_[cand.line2] = id.value;
  }
}

}  // namespace gestalt
