#include "engine/cones.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gestalt {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kOutlinePoints = 32;
// Way 2: base depths are tried in steps of half a pixel (the edge map's resolution is 1 px).
constexpr double kDepthStep = 0.5;

// The point where the lines through p (direction d) and q (direction e) meet; false when they
// are parallel.
bool Intersect(Vec2 p, Vec2 d, Vec2 q, Vec2 e, Vec2& out) {
  const double denom = Cross(d, e);
  if (std::abs(denom) < 1e-9) return false;
  const double s = Cross(q - p, e) / denom;
  out = p + d * s;
  return true;
}

Vec2 PieceDirection(const LineStore& lines, uint32_t piece) {
  const LineId id(piece);
  return Normalized(Vec2{lines.x2(id) - lines.x1(id), lines.y2(id) - lines.y1(id)});
}

}  // namespace

Status ConeOptions::Validate() const {
  const double kHuge = 1e9;
  for (const Status& s : {
           InRange("cones.min_ellipse_a", min_ellipse_a, 0, kHuge),
           InRange("cones.max_fold", max_fold, 0, kPi),
           InRange("cones.max_asymmetry", max_asymmetry, 1e-6, kPi),
           InRange("cones.min_side_balance", min_side_balance, 0, 1),
           InRange("cones.min_base_support", min_base_support, 0, 1),
           InRange("cones.max_base_depth", max_base_depth, 0, kHuge),
           InRange("cones.min_base_px", min_base_px, 0, kHuge),
           InRange("cones.min_apex_gap_px", min_apex_gap_px, 0, kHuge),
           InRange("cones.max_apex_gap", max_apex_gap, 0, kHuge),
           InRange("cones.mask_overlap", mask_overlap, 0, 1),
           InRange("cones.min_polarity", min_polarity, 0, 1),
           InRange("cones.min_apex_angle", min_apex_angle, 0, kPi),
           InRange("cones.max_apex_angle", max_apex_angle, 0, kPi),
           InRange("cones.min_base_depth_px", min_base_depth_px, 0, kHuge),
       }) {
    if (!s.ok()) return s;
  }
  if (min_apex_angle > max_apex_angle) {
    return InvalidArgument("cones.min_apex_angle exceeds cones.max_apex_angle");
  }
  return Status::Ok();
}

void ConeStore::Clear() {
  kind_.clear();
  apex_.clear();
  base_.clear();
  ellipse_.clear();
  side_[0].clear();
  side_[1].clear();
  base_support_.clear();
  asymmetry_.clear();
  polarity_.clear();
  sig_.clear();
  masked_by_.clear();
}

void ConeStore::Reserve(std::size_t n) {
  kind_.reserve(n);
  apex_.reserve(n);
  base_.reserve(n);
  ellipse_.reserve(n);
  side_[0].reserve(n);
  side_[1].reserve(n);
  base_support_.reserve(n);
  asymmetry_.reserve(n);
  polarity_.reserve(n);
  sig_.reserve(n);
  masked_by_.reserve(n);
}

ConeId ConeStore::Append(ConeKind kind, Vec2 apex, const Ellipse& base, uint32_t ellipse,
                         uint32_t side0, uint32_t side1, float base_support, float asymmetry,
                         float sig) {
  const ConeId id(Size());
  kind_.push_back(kind);
  apex_.push_back(apex);
  base_.push_back(base);
  ellipse_.push_back(ellipse);
  side_[0].push_back(side0);
  side_[1].push_back(side1);
  base_support_.push_back(base_support);
  asymmetry_.push_back(asymmetry);
  polarity_.push_back(1.0f);
  sig_.push_back(sig);
  masked_by_.push_back(ConeId());
  return id;
}

std::vector<Vec2> ConeStore::Outline(ConeId c) const {
  std::vector<Vec2> p;
  p.reserve(kOutlinePoints + 1);
  p.push_back(apex(c));
  for (int i = 0; i < kOutlinePoints; ++i) {
    p.push_back(EllipsePoint(base(c), kCurveTwoPi * i / kOutlinePoints));
  }
  return ConvexHull(std::move(p));
}

std::vector<std::size_t> ConeStore::ColumnSizes() const {
  return {kind_.size(),     apex_.size(),    base_.size(),         ellipse_.size(),
          side_[0].size(),  side_[1].size(), base_support_.size(), asymmetry_.size(),
          polarity_.size(), sig_.size(),     masked_by_.size()};
}

void ConeFormer::Prepare(const ConeOptions& options, const uint8_t* edges, int width, int height,
                         const EdgeMapView& gradient) {
  options_ = options;
  gradient_ = gradient;
  edges_ = edges;
  width_ = width;
  height_ = height;
  store_.Clear();
}

void ConeFormer::Reserve(uint32_t cones) {
  store_.Reserve(cones);
  order_.reserve(cones);
}

double ConeFormer::Asymmetry(Vec2 v0, Vec2 v1, Vec2 apex) const {
  const Vec2 centre = (v0 + v1) * 0.5;
  if (Distance(apex, centre) <= Distance(v0, centre)) return -1;
  const Vec2 axis = Normalized(v1 - v0);
  const Vec2 n{-axis.y, axis.x};
  const double t0 = std::acos(std::clamp(Dot(n, Normalized(apex - v0)), -1.0, 1.0));
  const double t1 = std::acos(std::clamp(Dot(n, Normalized(apex - v1)), -1.0, 1.0));
  const auto fold = [](double t) { return t > kPi / 2 ? kPi - t : t; };
  if (fold(t0) > options_.max_fold || fold(t1) > options_.max_fold) return -1;
  const double diff = std::abs(t0 - t1);
  return diff <= options_.max_asymmetry ? diff : -1;
}

bool ConeFormer::Known(uint32_t ellipse, uint32_t s0, uint32_t s1) const {
  for (uint32_t c = 0; c < store_.Size(); ++c) {
    const ConeId id(c);
    if (store_.ellipse(id) != ellipse) continue;
    const uint32_t t0 = store_.side(id, 0), t1 = store_.side(id, 1);
    if ((t0 == s0 && t1 == s1) || (t0 == s1 && t1 == s0)) return true;
  }
  return false;
}

void ConeFormer::OnEJunction(const LineGrouper& g, EJunctionId j, std::vector<ConeId>& out) {
  out.clear();
  const EJunctionStore& ej = g.e_junctions();
  const uint32_t e = ej.ellipse(j);
  if (g.ellipse_cap_only(e)) return;  // cap candidates are for cylinders alone
  const Ellipse& base = g.ellipse(e);
  if (base.a < options_.min_ellipse_a) return;
  for (EJunctionId k = ej.first_of_ellipse(e); k.valid(); k = ej.next_of_ellipse(k)) {
    if (k == j || ej.vertex(k) == ej.vertex(j) || ej.line(k) == ej.line(j)) continue;
    EJunctionId at[2] = {j, k};
    if (ej.vertex(j) != 0) std::swap(at[0], at[1]);
    if (Known(e, ej.line(at[0]), ej.line(at[1]))) continue;
    ChainEnd f[2];
    Vec2 v[2];
    for (int s = 0; s < 2; ++s) {
      f[s] = ChainFar(g, ej.line(at[s]), ej.end(at[s]));
      v[s] = EllipseVertex(base, s);
    }
    Vec2 apex;
    if (!Intersect(f[0].point, PieceDirection(g.lines(), f[0].piece), f[1].point,
                   PieceDirection(g.lines(), f[1].piece), apex)) {
      continue;
    }
    bool meet = true;
    for (int s = 0; s < 2; ++s) {
      const double side = Distance(v[s], f[s].point);
      const double tol = std::max(options_.min_apex_gap_px, options_.max_apex_gap * side);
      if (Distance(apex, f[s].point) > tol) meet = false;
    }
    if (!meet) continue;
    const double asym = Asymmetry(v[0], v[1], apex);
    if (asym < 0) continue;
    const double sig = g.ellipse_score(e) * (1 - asym / options_.max_asymmetry);
    const ConeId id =
        store_.Append(ConeKind::kEllipseBase, apex, base, e, ej.line(at[0]), ej.line(at[1]), 1.0f,
                      static_cast<float>(asym), static_cast<float>(sig));
    out.push_back(id);
  }
  if (!out.empty()) Mask();
}

void ConeFormer::OnTip(const LineGrouper& g, Vec2 tip, uint32_t line0, int end0, uint32_t line1,
                       int end1, std::vector<ConeId>& out) {
  out.clear();
  const uint32_t o0 = g.original(LineId(line0)).value, o1 = g.original(LineId(line1)).value;
  if (o0 == o1) return;
  // Both lines at the tip reach it (an L-junction's corner may lie far beyond its lines' ends: two
  // sides of a flat ellipse "meet" outside it). Tested first: every L-junction comes here.
  for (const auto& [piece, end] : {std::pair{line0, end0}, std::pair{line1, end1}}) {
    const double length = g.lines().length(LineId(piece));
    const double tol = std::max(options_.min_apex_gap_px, options_.max_apex_gap * length);
    if (Distance(tip, LineEndPoint(g.lines(), piece, end)) > tol) return;
  }
  const ChainEnd f0 = ChainFar(g, o0, end0), f1 = ChainFar(g, o1, end1);
  const double l0 = Distance(tip, f0.point), l1 = Distance(tip, f1.point);
  if (std::min(l0, l1) < options_.min_side_balance * std::max(l0, l1)) return;
  const Vec2 chord = f1.point - f0.point;
  const double w = Norm(chord);
  if (w < options_.min_base_px) return;
  const double tip_angle =
      std::acos(std::clamp(Dot(Normalized(f0.point - tip), Normalized(f1.point - tip)), -1.0, 1.0));
  if (tip_angle < options_.min_apex_angle || tip_angle > options_.max_apex_angle) return;
  const double asym = Asymmetry(f0.point, f1.point, tip);
  if (asym < 0) return;
  // The base: the front half of an ellipse over the chord, bulging away from the tip.
  const Vec2 mid = (f0.point + f1.point) * 0.5;
  const Vec2 u = chord * (1.0 / w);
  Vec2 n{-u.y, u.x};
  if (Dot(n, tip - mid) > 0) n = n * -1.0;
  const double a = w / 2;
  const double max_depth = options_.max_base_depth * a;
  // Quick probes first (most tips are corners of faces, with no edge across the chord's
  // middle): at a quarter, half and three quarters of the chord, an edgel somewhere in the
  // range of depths.
  for (const double t : {-0.5, 0.0, 0.5}) {
    bool found = false;
    for (double depth = 0; depth <= max_depth + 1e-9 && !found; depth += 1.0) {
      found =
          EdgeNear(edges_, width_, height_, mid + u * (a * t) + n * (depth * std::sqrt(1 - t * t)));
    }
    if (!found) return;
  }
  const int samples = std::max(8, static_cast<int>(std::lround(w)));
  int best = -1;
  double best_depth = 0;
  for (double depth = 0; depth <= max_depth + 1e-9; depth += kDepthStep) {
    int hit = 0;
    for (int k = 0; k < samples; ++k) {
      const double t = -1 + 2 * (k + 0.5) / samples;
      const Vec2 p = mid + u * (a * t) + n * (depth * std::sqrt(1 - t * t));
      if (EdgeNear(edges_, width_, height_, p)) ++hit;
    }
    if (hit > best) {
      best = hit;
      best_depth = depth;
    }
  }
  const double support = static_cast<double>(best) / samples;
  if (support < options_.min_base_support || best_depth < options_.min_base_depth_px) return;
  if (Known(ConeId::kInvalid, o0, o1)) return;
  // One contrast sign along the sides (outward: away from the other side) and the base.
  Polarity polarity;
  const Vec2 s0 = Normalized(f0.point - tip), s1 = Normalized(f1.point - tip);
  Vec2 n0{-s0.y, s0.x}, n1{-s1.y, s1.x};
  if (Dot(n0, f1.point - tip) > 0) n0 = n0 * -1.0;
  if (Dot(n1, f0.point - tip) > 0) n1 = n1 * -1.0;
  polarity.CountSegment(gradient_, tip, f0.point, n0);
  polarity.CountSegment(gradient_, tip, f1.point, n1);
  const double depth = std::max(kDepthStep, best_depth);
  for (int k = 0; k < samples; ++k) {
    const double t = -1 + 2 * (k + 0.5) / samples, q = std::sqrt(1 - t * t);
    const Vec2 p = mid + u * (a * t) + n * (depth * q);
    // The ellipse's outward normal there, (x / a^2, y / b^2) in its own frame.
    polarity.Count(gradient_, p, Normalized(u * (t / a) + n * (q / depth)));
  }
  if (polarity.consistency() < options_.min_polarity) return;
  Ellipse base;
  base.cx = mid.x;
  base.cy = mid.y;
  base.a = a;
  base.b = depth;
  base.angle = std::atan2(u.y, u.x);
  if (base.angle < 0) base.angle += kPi;
  if (base.angle >= kPi) base.angle -= kPi;
  // The base's supported length: a cone is found through its base (reference: sig of the
  // ellipse); long sides are no better evidence of a cone (the longest tips are bands).
  const double sig = support * 2 * a * (1 - asym / options_.max_asymmetry);
  const ConeId id =
      store_.Append(ConeKind::kDrawnBase, tip, base, ConeId::kInvalid, o0, o1,
                    static_cast<float>(support), static_cast<float>(asym), static_cast<float>(sig));
  store_.set_polarity(id, static_cast<float>(polarity.consistency()));
  out.push_back(id);
  Mask();
}

void ConeFormer::Mask() {
  MaskByOverlap<ConeId>(store_, order_, options_.mask_overlap, [&](ConeId c) {
    Box b;
    b.Add(store_.apex(c));
    b.Add(store_.base(c));
    return b;
  });
}

}  // namespace gestalt
