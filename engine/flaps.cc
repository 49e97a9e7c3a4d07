#include "engine/flaps.h"

#include <algorithm>
#include <cmath>

namespace gestalt {

namespace {
constexpr double kPi = 3.14159265358979323846;
// NestedThinTop: the strip between the two rectangles is at least this deep, or the larger
// rectangle is the smaller one again (fitted corners scatter by a pixel or two).
constexpr double kMinThinFacePx = 2.0;

// The closest pair of corners (i0, j0), then the closest remaining pair (i1, j1).
void InnerPairs(const std::array<Vec2, 4>& p, const std::array<Vec2, 4>& q, double d[4][4], int& i0,
                int& j0, int& i1, int& j1) {
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) d[i][j] = Distance(p[i], q[j]);
  }
  i0 = 0;
  j0 = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (d[i][j] < d[i0][j0]) {
        i0 = i;
        j0 = j;
      }
    }
  }
  i1 = -1;
  j1 = -1;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (i == i0 || j == j0) continue;
      if (i1 < 0 || d[i][j] < d[i1][j1]) {
        i1 = i;
        j1 = j;
      }
    }
  }
}

bool Neighbours(int a, int b) { return (a + 1) % 4 == b || (b + 1) % 4 == a; }
// Of a corner a's two neighbours, the one that is not b (a and b neighbours).
int OtherNeighbour(int a, int b) { return (a + 1) % 4 == b ? (a + 3) % 4 : (a + 1) % 4; }

double Bend(Vec2 a, Vec2 b) {
  return std::acos(std::clamp(Dot(Normalized(a), Normalized(b)), -1.0, 1.0));
}
}  // namespace

FlapId FlapStore::Append(RectangleId a, RectangleId b, const FlapGeometry& geo, double mean_gap,
                         double sig, bool bent, const RectangleStore& rects) {
  const FlapId id(Size());
  rect_.push_back({a, b});
  geo_.push_back(geo);
  mean_gap_.push_back(static_cast<float>(mean_gap));
  sig_.push_back(static_cast<float>(sig));
  bent_.push_back(bent ? 1 : 0);
  crossed_.push_back(rects.crossed(a) || rects.crossed(b) ? 1 : 0);
  const Vec2 mid = (geo.inner[0] + geo.inner[1]) * 0.5;
  rect_centre_.push_back({rects.centre(a), rects.centre(b)});
  rect_radius_.push_back({static_cast<float>(Distance(rects.centre(a), mid)),
                          static_cast<float>(Distance(rects.centre(b), mid))});
  masked_by_.push_back(FlapId::kInvalid);
  MaskNew(id.value);
  return id;
}

std::vector<Vec2> FlapStore::Outline(FlapId f) const {
  const FlapGeometry& g = geo_[f.value];
  return ConvexHull(
      {g.inner[0], g.inner[1], g.outer[0][0], g.outer[0][1], g.outer[1][0], g.outer[1][1]});
}

void FlapStore::Reserve(std::size_t n) {
  rect_.reserve(n);
  geo_.reserve(n);
  mean_gap_.reserve(n);
  sig_.reserve(n);
  bent_.reserve(n);
  crossed_.reserve(n);
  rect_centre_.reserve(n);
  rect_radius_.reserve(n);
  masked_by_.reserve(n);
}

void FlapStore::Clear() {
  rect_.clear();
  geo_.clear();
  mean_gap_.clear();
  sig_.clear();
  bent_.clear();
  crossed_.clear();
  rect_centre_.clear();
  rect_radius_.clear();
  masked_by_.clear();
}

void FlapStore::MaskNew(uint32_t k) {
  const auto masks = [&](uint32_t j, uint32_t i) {
    if (!(sig_[j] > sig_[i])) return false;
    const auto& cj = rect_centre_[j];
    const auto& ci = rect_centre_[i];
    const auto& ri = rect_radius_[i];
    const bool straight = Distance(cj[0], ci[0]) < ri[0] && Distance(cj[1], ci[1]) < ri[1];
    const bool crossed = Distance(cj[1], ci[0]) < ri[0] && Distance(cj[0], ci[1]) < ri[1];
    return straight || crossed;
  };
  const auto stronger = [&](uint32_t a, uint32_t b) { return sig_[a] > sig_[b]; };
  for (uint32_t i = 0; i < k; ++i) {
    if (masks(k, i) && (masked_by_[i] == FlapId::kInvalid || stronger(k, masked_by_[i]))) {
      masked_by_[i] = k;
    }
    if (masks(i, k) && (masked_by_[k] == FlapId::kInvalid || stronger(i, masked_by_[k]))) {
      masked_by_[k] = i;
    }
  }
}

bool TopSeenFromItsHeight(const FlapGeometry& geo, const FlapOptions& o) {
  if (o.thin_face_fraction <= 0) return false;
  const double depth[2] = {FaceDepth(geo, 0), FaceDepth(geo, 1)};
  const int thin = depth[0] < depth[1] ? 0 : 1, thick = 1 - thin;
  const Vec2 edge = geo.inner[1] - geo.inner[0];
  if (depth[thin] >= o.thin_face_fraction * std::min(depth[thick], Norm(edge))) return false;
  if (UndirectedAngle(edge, Vec2{1, 0}) > o.upright_tolerance) return false;
  // The thin face lies above the common edge (image y grows downwards), the thick one hangs
  // from it with upright sides.
  const double edge_y = (geo.inner[0].y + geo.inner[1].y) / 2;
  const double thin_y = (geo.outer[thin][0].y + geo.outer[thin][1].y) / 2;
  if (!(thin_y < edge_y)) return false;
  for (int k = 0; k < 2; ++k) {
    const Vec2 side = geo.outer[thick][k] - geo.inner[k];
    if (side.y <= 0 || UndirectedAngle(side, Vec2{0, 1}) > o.upright_tolerance) return false;
  }
  return true;
}

bool NestedThinTop(const std::array<Vec2, 4>& inner, const std::array<Vec2, 4>& outer,
                   const FlapOptions& o, FlapGeometry& geo, double& mean_gap) {
  if (!o.nested_tops) return false;
  double d[4][4];
  int i[2], j[2];
  InnerPairs(inner, outer, d, i[0], j[0], i[1], j[1]);
  if (!Neighbours(i[0], i[1]) || !Neighbours(j[0], j[1])) return false;
  // The shared side: its ends coincide as a flap's inner corners do.
  const double base = Distance(inner[i[0]], inner[i[1]]);
  const double gap[2] = {d[i[0]][j[0]], d[i[1]][j[1]]};
  if (std::max(gap[0], gap[1]) > o.max_gap_fraction * base) return false;
  for (int k = 0; k < 2; ++k) {
    const int a = OtherNeighbour(i[k], i[1 - k]), b = OtherNeighbour(j[k], j[1 - k]);
    const Vec2 side_in = inner[a] - inner[i[k]], side_out = outer[b] - outer[j[k]];
    // The face's side runs straight on into the larger rectangle's, beyond its own end.
    if (Norm(side_out) < Norm(side_in) + kMinThinFacePx) return false;
    if (Bend(side_in, side_out) > o.min_bend) return false;
    geo.inner[k] = inner[a];
    geo.outer[0][k] = (inner[i[k]] + outer[j[k]]) * 0.5;
    geo.outer[1][k] = outer[b];
  }
  mean_gap = (gap[0] + gap[1]) / 2;
  return TopSeenFromItsHeight(geo, o);
}

void FlapFormer::Prepare(const FlapOptions& options) {
  options_ = options;
  store_.Clear();
}

void FlapFormer::OnRectangle(const ClosureStore& closures, const RectangleStore& rects,
                             RectangleId r, std::vector<FlapId>& created) {
  created.clear();
  const ClosureId cr = rects.closure(r);
  for (uint32_t o = 0; o < r.value; ++o) {
    const RectangleId q(o);
    const ClosureId cq = rects.closure(q);
    if (cq == cr) continue;
    const double faces = static_cast<double>(rects.sig(r)) + rects.sig(q);
    // A face and its thin top inside the box's silhouette (FlapOptions::nested_tops). Such a
    // pair shares lines in the same sense, so it is tested before the superposition test.
    FlapGeometry nested;
    double nested_gap = 0;
    const bool r_inside =
        NestedThinTop(rects.corners(r), rects.corners(q), options_, nested, nested_gap);
    if (r_inside ||
        NestedThinTop(rects.corners(q), rects.corners(r), options_, nested, nested_gap)) {
      const double sig = std::max(0.0, faces - options_.gap_penalty * nested_gap);
      if (sig >= options_.min_sig_fraction * faces) {
        created.push_back(r_inside ? store_.Append(r, q, nested, nested_gap, sig, false, rects)
                                   : store_.Append(q, r, nested, nested_gap, sig, false, rects));
      }
      continue;
    }
    // A shared line, every shared line in opposite senses.
    int shared = 0;
    bool superposed = false;
    for (uint32_t a = 0; a < closures.size(cr) && !superposed; ++a) {
      const ClosureStep& sa = closures.step(cr, a);
      for (uint32_t b = 0; b < closures.size(cq); ++b) {
        const ClosureStep& sb = closures.step(cq, b);
        if (sa.line != sb.line) continue;
        if (sa.sense == sb.sense) {
          superposed = true;
          break;
        }
        ++shared;
      }
    }
    if (superposed) continue;
    // Inner corners: the closest pair, then the closest remaining pair.
    const auto& pr = rects.corners(r);
    const auto& pq = rects.corners(q);
    double d[4][4];
    int i0, j0, i1, j1;
    InnerPairs(pr, pq, d, i0, j0, i1, j1);
    if (!Neighbours(i0, i1) || !Neighbours(j0, j1)) continue;
    const double mean_gap = (d[i0][j0] + d[i1][j1]) / 2;
    FlapGeometry geo;
    geo.inner = {(pr[i0] + pq[j0]) * 0.5, (pr[i1] + pq[j1]) * 0.5};
    const double edge = Distance(geo.inner[0], geo.inner[1]);
    if (std::max(d[i0][j0], d[i1][j1]) > options_.max_gap_fraction * edge) continue;
    // Without a shared line (the common edge was found as different pieces of a split line,
    // or as two lines), the rectangles must lie on opposite sides of the common edge.
    if (shared == 0) {
      const Vec2 axis = geo.inner[1] - geo.inner[0];
      const double sr = Cross(axis, rects.centre(r) - geo.inner[0]);
      const double sq = Cross(axis, rects.centre(q) - geo.inner[0]);
      if (!(sr * sq < 0)) continue;
    }
    // Outer corner next to inner k: the neighbour of the inner corner that is not inner.
    geo.outer[0] = {pr[OtherNeighbour(i0, i1)], pr[OtherNeighbour(i1, i0)]};
    geo.outer[1] = {pq[OtherNeighbour(j0, j1)], pq[OtherNeighbour(j1, j0)]};
    // Two faces of one cuboid meet at an angle: at each inner corner the two rectangles'
    // edges leaving the common edge are not one straight continuation.
    bool bent = true;
    for (int k = 0; k < 2 && bent; ++k) {
      bent = Bend(geo.outer[0][k] - geo.inner[k], geo.outer[1][k] - geo.inner[k]) <=
             kPi - options_.min_bend;
    }
    if (!bent && !TopSeenFromItsHeight(geo, options_)) continue;
    const double sig = std::max(0.0, faces - options_.gap_penalty * mean_gap);
    if (sig < options_.min_sig_fraction * faces) continue;
    created.push_back(store_.Append(r, q, geo, mean_gap, sig, bent, rects));
  }
}

}  // namespace gestalt
