#include "engine/cubes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

namespace gestalt {

namespace {
// MaskNew clips one cube outline (at most 8 vertices) by another: 8 + 8.
constexpr std::size_t kCubeClipVertices = 16;
constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr uint8_t kUnknown = 2;      // CubeFormer::flap_fold_runs_on_: a flap OnFlap has not seen
constexpr int kEllipseSamples = 32;  // way 5: points of an ellipse tested against a hexagon
constexpr double kEllipseSlackPx = 1.5;  // ... taken this far inside it

double DirectedAngle(Vec2 a, Vec2 b) {
  return std::acos(std::clamp(Dot(Normalized(a), Normalized(b)), -1.0, 1.0));
}

// Is p strictly inside the convex polygon `hull` (positive shoelace area)?
bool Inside(std::span<const Vec2> hull, Vec2 p) {
  if (hull.size() < 3) return false;
  for (std::size_t k = 0; k < hull.size(); ++k) {
    if (Cross(hull[(k + 1) % hull.size()] - hull[k], p - hull[k]) <= 0) return false;
  }
  return true;
}
}  // namespace

// --- store ---

int Evidence(CubeKind k) {
  switch (k) {
    case CubeKind::kThreeFlaps:
      return 2;
    case CubeKind::kClosedFlap:
      return 1;
    case CubeKind::kTwoFaces:
    case CubeKind::kSilhouette:
      return 0;
  }
  return 0;
}

CubeId CubeStore::Append(CubeKind kind, const CubeGeometry& geo,
                         const std::array<uint32_t, 3>& flaps, uint32_t closing_l,
                         double parallelity, double ratio, double sig, bool valid, double edge_step,
                         bool fold_runs_on, double front_shading, const SeenFaces* seen_faces) {
  const CubeId id(Size());
  kind_.push_back(kind);
  geo_.push_back(geo);
  flaps_.push_back(flaps);
  closing_l_.push_back(closing_l);
  parallelity_.push_back(static_cast<float>(parallelity));
  ratio_.push_back(static_cast<float>(ratio));
  sig_.push_back(static_cast<float>(sig));
  edge_step_.push_back(static_cast<float>(edge_step));
  front_shading_.push_back(static_cast<float>(front_shading));
  valid_.push_back(valid ? 1 : 0);
  fold_runs_on_.push_back(fold_runs_on ? 1 : 0);
  Vec2 c{0, 0};
  for (int k = 1; k <= 6; ++k) c = c + geo.v[k] * (1.0 / 6);
  double r = 0;
  for (int k = 1; k <= 6; ++k) r = std::max(r, Distance(c, geo.v[k]));
  centre_.push_back(c);
  radius_.push_back(static_cast<float>(r));
  std::array<Vec2, 8> points = geo.v;
  std::array<Vec2, 16> hull{};
  const std::size_t n = ConvexHullInto(points, hull);
  std::array<Vec2, 8> kept{};
  double reach = 0;
  for (std::size_t k = 0; k < n; ++k) {
    kept[k] = hull[k];
    reach = std::max(reach, Distance(c, hull[k]));
  }
  hull_.push_back(kept);
  hull_size_.push_back(static_cast<uint8_t>(n));
  hull_area_.push_back(static_cast<float>(
      n >= 3 ? std::abs(PolygonArea(std::span<const Vec2>(kept.data(), n))) : 0.0));
  hull_radius_.push_back(static_cast<float>(reach));
  masked_by_.push_back(CubeId::kInvalid);
  claimed_by_.push_back(CubeId::kInvalid);
  if (seen_faces != nullptr) {
    seen_index_.push_back(static_cast<uint32_t>(seen_faces_.size()));
    seen_faces_.push_back(*seen_faces);
    double area = 0;
    for (const auto& face : *seen_faces) area += std::abs(PolygonArea(face));
    seen_faces_area_.push_back(static_cast<float>(area));
  } else {
    seen_index_.push_back(kNoSeenFaces);
  }
  MaskNew(id.value);
  return id;
}

std::vector<Vec2> CubeStore::Outline(CubeId c) const {
  const auto& h = hull_[c.value];
  return {h.begin(), h.begin() + hull_size_[c.value]};
}

void CubeStore::Reserve(std::size_t n) {
  kind_.reserve(n);
  geo_.reserve(n);
  flaps_.reserve(n);
  closing_l_.reserve(n);
  for (auto* c : {&parallelity_, &ratio_, &sig_, &edge_step_, &front_shading_, &radius_,
                  &hull_area_, &hull_radius_}) {
    c->reserve(n);
  }
  hull_.reserve(n);
  hull_size_.reserve(n);
  valid_.reserve(n);
  fold_runs_on_.reserve(n);
  centre_.reserve(n);
  masked_by_.reserve(n);
  claimed_by_.reserve(n);
  seen_index_.reserve(n);
  seen_faces_.reserve(n);
  seen_faces_area_.reserve(n);
}

void CubeStore::Clear() {
  kind_.clear();
  geo_.clear();
  flaps_.clear();
  closing_l_.clear();
  parallelity_.clear();
  ratio_.clear();
  sig_.clear();
  edge_step_.clear();
  front_shading_.clear();
  valid_.clear();
  fold_runs_on_.clear();
  centre_.clear();
  radius_.clear();
  hull_.clear();
  hull_size_.clear();
  hull_area_.clear();
  hull_radius_.clear();
  masked_by_.clear();
  claimed_by_.clear();
  seen_index_.clear();
  seen_faces_.clear();
  seen_faces_area_.clear();
}

void CubeStore::MaskNew(uint32_t k) {
  // Stronger: more evidence (faces seen and how), then sig.
  const auto stronger = [&](uint32_t a, uint32_t b) {
    const int ea = Evidence(kind_[a]), eb = Evidence(kind_[b]);
    return ea != eb ? ea > eb : sig_[a] > sig_[b];
  };
  const bool by_overlap = mask_overlap_ > 0;
  for (uint32_t i = 0; i < k; ++i) {
    // The outlines' intersection, once per pair (0 when they cannot meet).
    double inter = 0;
    if (by_overlap && Distance(centre_[k], centre_[i]) < hull_radius_[k] + hull_radius_[i]) {
      inter = SeenIntersection(k, i);
    }
    const auto masks = [&](uint32_t j, uint32_t m) {
      if (valid_[j] == 0 || !stronger(j, m)) return false;
      if (!by_overlap) return Distance(centre_[j], centre_[m]) < radius_[m];
      return Covered(m, inter) >= mask_overlap_;
    };
    if (masks(k, i) && (masked_by_[i] == CubeId::kInvalid || stronger(k, masked_by_[i]))) {
      masked_by_[i] = k;
    }
    if (masks(i, k) && (masked_by_[k] == CubeId::kInvalid || stronger(i, masked_by_[k]))) {
      masked_by_[k] = i;
    }
  }
}

double CubeStore::SeenIntersection(uint32_t a, uint32_t b) const {
  const auto outline = [&](uint32_t c) {
    return std::span<const Vec2>(hull_[c].data(), hull_size_[c]);
  };
  const SeenFaces* fa = seen_faces(CubeId(a));
  const SeenFaces* fb = seen_faces(CubeId(b));
  if (fa == nullptr && fb == nullptr) {
    return ConvexIntersectionArea<kCubeClipVertices>(outline(a), outline(b));
  }
  if (fa == nullptr) {
    std::swap(fa, fb);
    std::swap(a, b);
  }
  // a has seen faces (disjoint quadrilaterals): sum their overlaps with b's region.
  double sum = 0;
  for (const auto& face : *fa) {
    if (fb == nullptr) {
      sum += ConvexIntersectionArea<kCubeClipVertices>(face, outline(b));
    } else {
      for (const auto& other : *fb) sum += ConvexIntersectionArea<kCubeClipVertices>(face, other);
    }
  }
  return sum;
}

double CubeStore::Covered(uint32_t i, double intersection) const {
  const uint32_t k = seen_index_[i];
  const double area = k == kNoSeenFaces ? hull_area_[i] : seen_faces_area_[k];
  return area > 0 ? intersection / area : 0;
}

void ClaimByCylinders(CubeStore& cubes, CylinderStore& cylinders, std::span<const uint8_t> weak,
                      double overlap, bool weak_cubes_claim) {
  const auto is_weak = [&](uint32_t k) { return k < weak.size() && weak[k] != 0; };
  const auto cube_box = [&](CubeId id) {
    Box box;
    for (const Vec2& p : cubes.geometry(id).v) box.Add(p);
    return box;
  };
  const auto cylinder_box = [&](CylinderId c) {
    Box box;
    box.Add(cylinders.cap(c, 0));
    box.Add(cylinders.cap(c, 1));
    return box;
  };
  for (uint32_t k = 0; k < cylinders.Size(); ++k) {
    cylinders.set_claimed_by_cube(CylinderId(k), CylinderId::kInvalid);
  }
  for (uint32_t i = 0; i < cubes.Size(); ++i) {
    const CubeId id(i);
    cubes.set_claimed_by(id, CubeId::kInvalid);
    if (cubes.masked(id) || Evidence(cubes.kind(id)) > 0) continue;
    const Box box = cube_box(id);
    for (uint32_t k = 0; k < cylinders.Size(); ++k) {
      const CylinderId c(k);
      if (cylinders.masked(c) || is_weak(k)) continue;
      if (BoxIoU(box, cylinder_box(c)) >= overlap) {
        cubes.set_claimed_by(id, k);
        break;
      }
    }
  }
  for (uint32_t k = 0; k < cylinders.Size(); ++k) {
    const CylinderId c(k);
    if (!is_weak(k) || cylinders.masked(c)) continue;
    const Box cb = cylinder_box(c);
    double best = overlap;  // the cube that holds most of it, at least `overlap`
    for (uint32_t i = 0; i < cubes.Size(); ++i) {
      if (cubes.masked(CubeId(i))) continue;
      if (!weak_cubes_claim && Evidence(cubes.kind(CubeId(i))) == 0) continue;
      const double inside = BoxInside(cb, cube_box(CubeId(i)));
      if (inside >= best) {
        best = inside;
        cylinders.set_claimed_by_cube(c, i);
      }
    }
  }
}

// --- former ---

void CubeFormer::Prepare(const CubeOptions& options, const uint8_t* edges, int width, int height,
                         const EdgeMapView& gradient) {
  options_ = options;
  edges_ = edges;
  gradient_ = gradient;
  width_ = width;
  height_ = height;
  store_.Clear();
  store_.set_mask_overlap(options.mask_overlap);
  candidates_.clear();
  flap_of_pair_.Clear();
  flap_fold_runs_on_.clear();
  seen_.Clear();
}

void CubeFormer::Reserve(uint32_t cubes, uint32_t keys, uint32_t candidates, uint32_t flaps,
                         uint32_t closure_lines) {
  store_.Reserve(cubes);
  outline_.reserve(closure_lines);
  seen_.Reserve(keys);
  candidates_.reserve(candidates);
  flap_of_pair_.Reserve(flaps);  // at most one key per flap
  cut_pairs_.reserve(flaps);
  flap_fold_runs_on_.reserve(flaps);
}

bool CubeFormer::Measure(const CubeOptions& o, CubeGeometry& geo, double& parallelity,
                         double& ratio) {
  auto& v = geo.v;
  const Vec2 c = v[0];
  const double k = o.hidden_shortening;
  v[7] = ((v[4] + (v[3] - c) * k) + (v[5] + (v[1] - c) * k) + (v[6] + (v[2] - c) * k)) * (1.0 / 3);
  // The 3 visible edges of each direction (header: layout).
  const std::array<std::array<std::array<int, 2>, 3>, 3> edges = {{
      {{{0, 1}, {2, 4}, {3, 6}}},
      {{{0, 2}, {1, 4}, {3, 5}}},
      {{{0, 3}, {2, 5}, {1, 6}}},
  }};
  parallelity = 0;
  std::array<double, 3> mean_len{};
  for (int d = 0; d < 3; ++d) {
    std::array<Vec2, 3> e;
    for (int q = 0; q < 3; ++q) {
      e[q] = v[edges[d][q][1]] - v[edges[d][q][0]];
      mean_len[d] += Norm(e[q]) / 3;
    }
    parallelity +=
        UndirectedAngle(e[0], e[1]) + UndirectedAngle(e[1], e[2]) + UndirectedAngle(e[2], e[0]);
  }
  const double lo = *std::min_element(mean_len.begin(), mean_len.end());
  const double hi = *std::max_element(mean_len.begin(), mean_len.end());
  ratio = lo > 1e-9 ? hi / lo : 1e9;
  // Three faces seen: the common vertex lies inside the silhouette of the other six.
  std::array<Vec2, 6> outer;
  std::copy(v.begin() + 1, v.begin() + 7, outer.begin());
  std::array<Vec2, 12> hull;  // room for 2 x 6
  const std::size_t n_hull = ConvexHullInto(outer, hull);
  const bool centre_inside = Inside({hull.data(), n_hull}, c);
  return centre_inside && parallelity <= o.max_parallelity && ratio <= o.max_ratio;
}

double CubeFormer::EdgeStep(Vec2 a, Vec2 b, double* contrast) const {
  const EdgeMapView& g = gradient_;
  const double len = Distance(a, b);
  if (g.gx == nullptr || g.gy == nullptr || len < 1) return -1;
  const Vec2 d = (b - a) * (1.0 / len), n{-d.y, d.x};
  constexpr int kReach = kEdgeStepReachPx;
  std::array<double, 2 * kReach + 1> profile{};
  const int samples = std::max(kEdgeStepMinSamples, static_cast<int>(kEdgeStepMiddle * len));
  int used = 0;
  for (int i = 0; i < samples; ++i) {
    const double t = 0.5 - kEdgeStepMiddle / 2 + kEdgeStepMiddle * (i + 0.5) / samples;
    const Vec2 p = a + d * (len * t);
    // The whole profile inside the image, or none of it.
    const Vec2 lo = p - n * kReach, hi = p + n * kReach;
    if (std::min(lo.x, hi.x) < 0 || std::min(lo.y, hi.y) < 0 ||
        std::max(lo.x, hi.x) > g.width - 1 || std::max(lo.y, hi.y) > g.height - 1) {
      continue;
    }
    for (int k = -kReach; k <= kReach; ++k) {
      const Vec2 q = p + n * k;
      const std::size_t at =
          static_cast<std::size_t>(RoundToPixel(q.y)) * static_cast<std::size_t>(g.width) +
          static_cast<std::size_t>(RoundToPixel(q.x));
      profile[static_cast<std::size_t>(k + kReach)] += g.gx[at] * n.x + g.gy[at] * n.y;
    }
    ++used;
  }
  if (used == 0) return -1;
  double sum = 0, magnitude = 0;
  for (const double v : profile) {
    sum += v;
    magnitude += std::abs(v);
  }
  if (contrast != nullptr) *contrast = magnitude / used;
  return magnitude > 0 ? std::abs(sum) / magnitude : -1;
}

double CubeFormer::FlapEdgeStep(const FlapGeometry& geo) const {
  double weighted = 0, length = 0;
  const auto add = [&](Vec2 p, Vec2 q) {
    double contrast = 0;
    const double s = EdgeStep(p, q, &contrast);
    if (s < 0) return;
    weighted += s * contrast * Distance(p, q);
    length += contrast * Distance(p, q);
  };
  add(geo.inner[0], geo.inner[1]);  // the fold
  for (int r = 0; r < 2; ++r) {
    add(geo.outer[r][0], geo.outer[r][1]);
    for (int k = 0; k < 2; ++k) add(geo.inner[k], geo.outer[r][k]);
  }
  return length > 0 ? weighted / length : -1;
}

void CubeFormer::OnFlap(const LineGrouper& g, const RectangleStore& rects, const FlapStore& flaps,
                        FlapId f, std::vector<CubeId>& created) {
  created.clear();
  cut_pairs_.clear();
  const RectangleId a = flaps.rectangle(f, 0), b = flaps.rectangle(f, 1);
  const auto key = [](RectangleId x, RectangleId y) {
    return (static_cast<uint64_t>(std::min(x.value, y.value)) << 32) | std::max(x.value, y.value);
  };
  flap_of_pair_.Insert(key(a, b), f.value);
  // Way 1: F = {A, B}, F1 = {A, X} (or {B, X}), F2 = the other two.
  bool triple = false;
  for (uint32_t o = 0; o < f.value; ++o) {
    const FlapId f1(o);
    const RectangleId c0 = flaps.rectangle(f1, 0), c1 = flaps.rectangle(f1, 1);
    RectangleId shared, open_f, open_f1;
    if (c0 == a || c1 == a) {
      shared = a;
      open_f = b;
      open_f1 = c0 == a ? c1 : c0;
    } else if (c0 == b || c1 == b) {
      shared = b;
      open_f = a;
      open_f1 = c0 == b ? c1 : c0;
    } else {
      continue;
    }
    if (open_f1 == open_f || open_f1 == shared) continue;
    const uint32_t* f2 = flap_of_pair_.Find(key(open_f, open_f1));
    if (f2 == nullptr) {
      if (options_.cut_faces) cut_pairs_.push_back({o, shared.value});
      continue;
    }
    triple = true;
    FromThreeRectangles(rects, flaps, {f.value, o, *f2}, {shared, open_f, open_f1}, created);
  }
  const FlapGeometry& geo = flaps.geometry(f);
  const bool fold_runs_on = FoldRunsOn(rects, flaps, f);
  if (flap_fold_runs_on_.size() <= f.value) flap_fold_runs_on_.resize(f.value + 1, kUnknown);
  flap_fold_runs_on_[f.value] = fold_runs_on ? 1 : 0;
  if (options_.two_faces) {
    CubeGeometry two;
    const Vec2 mid = (geo.inner[0] + geo.inner[1]) * 0.5;
    two.v = {mid,
             geo.inner[0],
             geo.inner[1],
             geo.outer[0][0],
             geo.outer[0][1],
             geo.outer[1][0],
             geo.outer[1][1],
             mid};
    if (!Duplicate(two, CubeKind::kTwoFaces)) {
      const double step = options_.min_edge_step > 0 ? FlapEdgeStep(geo) : -1;
      const bool stepped = step < 0 || step >= options_.min_edge_step;
      const double shading = flaps.bent(f) ? -1 : FrontShading(geo);
      const bool valid = stepped && !fold_runs_on && !flaps.crossed(f) &&
                         (shading < 0 || shading < options_.max_front_shading);
      created.push_back(store_.Append(CubeKind::kTwoFaces, two, {f.value, kNone, kNone}, kNone, 0,
                                      1, options_.two_face_weight * flaps.sig(f), valid, step,
                                      fold_runs_on, shading));
    }
  }
  // Way 2 (reference 8.2: only when no 3-flap cube exists): candidates for a closing corner --
  // none when the fold runs on (CubeOptions::fold_extension), and none for a flap without a
  // bend (a thin top seen from its height): its faces' edges leave the common edge in nearly
  // opposite directions, and the third face predicted from them is a sliver along one side.
  if (triple) return;
  if (!fold_runs_on && flaps.bent(f)) {
    for (int k = 0; k < 2; ++k) {
      const Vec2 c = geo.inner[k], r = geo.outer[0][k], q = geo.outer[1][k];
      const Vec2 p = r + q - c;
      Candidate cand{f.value,
                     k,
                     p,
                     std::max(options_.close_min_px,
                              options_.close_fraction * std::min(Distance(r, c), Distance(q, c))),
                     Normalized(r - p),
                     Normalized(q - p),
                     false};
      for (uint32_t l = 0; l < g.l_junctions().Size() && !cand.closed; ++l) {
        TryClose(g, flaps, cand, l, created);
      }
      if (!cand.closed && options_.edge_closing && Distance(r, p) >= options_.min_edge_px &&
          Distance(q, p) >= options_.min_edge_px &&
          EdgeSupport(r, p) >= options_.min_edge_support &&
          EdgeSupport(q, p) >= options_.min_edge_support) {
        cand.closed = true;
        CubeGeometry cube;
        cube.v = {c, geo.inner[1 - k], r, q, geo.outer[0][1 - k], p, geo.outer[1][1 - k], Vec2{}};
        double parallelity, ratio;
        const bool valid = Measure(options_, cube, parallelity, ratio) && !flaps.crossed(f);
        const double sig =
            3.0 * flaps.sig(f) / (2.0 * std::max(parallelity, options_.min_parallelity));
        if (!Duplicate(cube, CubeKind::kClosedFlap)) {
          created.push_back(store_.Append(CubeKind::kClosedFlap, cube, {f.value, kNone, kNone},
                                          kNone, parallelity, ratio, sig, valid));
        }
      }
      if (!cand.closed) candidates_.push_back(cand);
    }
  }
  // Way 6, after ways 2 and 4 (a corner they close is seen, and keeps their cube): the new flap
  // closed by an earlier one's cut face, or the earlier one by the new one's. Both flaps bend
  // and end at their corners, as way 2 asks of its flap.
  if (fold_runs_on || !flaps.bent(f)) return;
  for (const auto& [o, shared] : cut_pairs_) {
    if (!flaps.bent(FlapId(o))) continue;
    const uint8_t known = flap_fold_runs_on_[o];  // o < f: sized above
    if (known == kUnknown ? FoldRunsOn(rects, flaps, FlapId(o)) : known != 0) continue;
    if (!TryCutFace(rects, flaps, f, FlapId(o), RectangleId(shared), created)) {
      TryCutFace(rects, flaps, FlapId(o), f, RectangleId(shared), created);
    }
  }
}

bool CubeFormer::TryCutFace(const RectangleStore& rects, const FlapStore& flaps, FlapId whole,
                            FlapId cut, RectangleId shared, std::vector<CubeId>& created) {
  const FlapGeometry& g = flaps.geometry(whole);
  const FlapGeometry& h = flaps.geometry(cut);
  const int ge = flaps.rectangle(whole, 0) == shared ? 0 : 1;  // E's index in each flap
  const int he = flaps.rectangle(cut, 0) == shared ? 0 : 1;
  const double tol =
      MergeTolerance(rects, {shared, flaps.rectangle(whole, 1 - ge), flaps.rectangle(cut, 1 - he)});
  for (int k = 0; k < 2; ++k) {
    // C: the corner of E where both flaps' common edges end; e: E's other corner on the cut
    // flap's common edge; x: X's corner next to C, the far end of the edge X and the third
    // face share.
    const Vec2 c = g.inner[k], e = g.outer[ge][k], x = g.outer[1 - ge][k];
    for (int m = 0; m < 2; ++m) {
      if (Distance(h.inner[m], c) > tol || Distance(h.inner[1 - m], e) > tol) continue;
      // Y's sides leave C and e along C -> x, and end short of x.
      const Vec2 y = h.outer[1 - he][m], ye = h.outer[1 - he][1 - m];
      const Vec2 along = x - c;
      const double length = Norm(along);
      if (length <= 0 || DirectedAngle(y - c, along) > options_.close_angle ||
          DirectedAngle(ye - e, along) > options_.close_angle) {
        continue;
      }
      const double most = options_.max_cut_fraction * length;
      if (Dot(y - c, along) / length > most || Dot(ye - e, along) / length > most) continue;
      CubeGeometry cube;
      cube.v = {c,         g.inner[1 - k],    g.outer[0][k], g.outer[1][k], g.outer[0][1 - k],
                e + x - c, g.outer[1][1 - k], Vec2{}};
      double parallelity, ratio;
      const bool valid = Measure(options_, cube, parallelity, ratio) && !flaps.crossed(whole) &&
                         !flaps.crossed(cut);
      const double sig =
          3.0 * flaps.sig(whole) / (2.0 * std::max(parallelity, options_.min_parallelity));
      if (Duplicate(cube, CubeKind::kClosedFlap)) return true;
      // The faces as the flaps merged their corners: E and X share C -> V1, E and Y C -> e.
      const Vec2 v1 = g.inner[1 - k];
      const SeenFaces seen = {{{c, v1, g.outer[ge][1 - k], e},
                               {c, v1, g.outer[1 - ge][1 - k], x},
                               {h.inner[m], h.inner[1 - m], ye, y}}};
      created.push_back(store_.Append(CubeKind::kClosedFlap, cube, {whole.value, cut.value, kNone},
                                      kNone, parallelity, ratio, sig, valid, -1, false, -1, &seen));
      return true;
    }
  }
  return false;
}

void CubeFormer::OnLJunction(const LineGrouper& g, const FlapStore& flaps, uint32_t l,
                             std::vector<CubeId>& created) {
  created.clear();
  for (Candidate& c : candidates_) {
    if (!c.closed) TryClose(g, flaps, c, l, created);
  }
}

bool CubeFormer::TryClose(const LineGrouper& g, const FlapStore& flaps, Candidate& c, uint32_t l,
                          std::vector<CubeId>& created) {
  const LJunctionStore& lj = g.l_junctions();
  const LJunctionId j(l);
  const Vec2 p{lj.x(j), lj.y(j)};
  if (Distance(p, c.predicted) > c.radius) return false;
  const Vec2 dl = ArmDirection(g.lines(), lj.line(j, 0).value, lj.end(j, 0));
  const Vec2 dr = ArmDirection(g.lines(), lj.line(j, 1).value, lj.end(j, 1));
  const double a = options_.close_angle;
  const bool fits = (DirectedAngle(dl, c.to_r) <= a && DirectedAngle(dr, c.to_q) <= a) ||
                    (DirectedAngle(dl, c.to_q) <= a && DirectedAngle(dr, c.to_r) <= a);
  if (!fits) return false;
  c.closed = true;
  const FlapGeometry& fg = flaps.geometry(FlapId(c.flap));
  const int k = c.centre;
  CubeGeometry geo;
  // C, V1 = the shared edge's other end, V2 = oR(C), V3 = oR'(C), F12 = oR(V1), F23 = the
  // closing corner, F31 = oR'(V1).
  geo.v = {fg.inner[k], fg.inner[1 - k],    fg.outer[0][k], fg.outer[1][k], fg.outer[0][1 - k],
           p,           fg.outer[1][1 - k], Vec2{}};
  double parallelity, ratio;
  const bool valid = Measure(options_, geo, parallelity, ratio) && !flaps.crossed(FlapId(c.flap));
  const double sig =
      3.0 * flaps.sig(FlapId(c.flap)) / (2.0 * std::max(parallelity, options_.min_parallelity));
  if (Duplicate(geo, CubeKind::kClosedFlap)) return true;
  created.push_back(store_.Append(CubeKind::kClosedFlap, geo, {c.flap, kNone, kNone}, l,
                                  parallelity, ratio, sig, valid));
  return true;
}

void CubeFormer::OnClosure(const LineGrouper& g, const ClosureStore& closures, ClosureId c,
                           std::vector<CubeId>& created) {
  created.clear();
  if (!options_.silhouettes || closures.size(c) < 6) return;
  std::vector<Vec2>& p = outline_;
  p.clear();
  for (uint32_t k = 0; k < closures.size(c); ++k) {
    const ClosureStep& st = closures.step(c, k);
    p.push_back({st.x, st.y});
  }
  // Drop the flattest vertex while the outline turns there by less than the minimum.
  const auto turn = [&](std::size_t i) {
    const std::size_t n = p.size();
    const Vec2 a = p[i] - p[(i + n - 1) % n], b = p[(i + 1) % n] - p[i];
    return std::abs(std::atan2(Cross(a, b), Dot(a, b)));
  };
  while (p.size() > 6) {
    std::size_t flat = 0;
    double flat_turn = turn(0);
    for (std::size_t i = 1; i < p.size(); ++i) {
      const double t = turn(i);
      if (t < flat_turn) {
        flat_turn = t;
        flat = i;
      }
    }
    if (flat_turn >= options_.silhouette_min_turn) return;
    p.erase(p.begin() + static_cast<std::ptrdiff_t>(flat));
  }
  if (p.size() != 6) return;
  for (std::size_t i = 0; i < 6; ++i) {
    if (turn(i) < options_.silhouette_min_turn) return;
  }
  std::array<Vec2, 6> h;
  std::copy(p.begin(), p.end(), h.begin());
  if (PolygonArea(h) < 0) std::reverse(h.begin(), h.end());
  double angle_sum = 0;
  for (int i = 0; i < 3; ++i) {
    const Vec2 e = h[(i + 1) % 6] - h[i], o = h[(i + 4) % 6] - h[i + 3];
    const double angle = UndirectedAngle(e, o);
    if (angle > options_.silhouette_max_angle) return;
    const double le = Norm(e), lo = Norm(o);
    if (std::max(le, lo) > options_.silhouette_max_length_ratio * std::min(le, lo)) return;
    angle_sum += angle;
  }
  // The same outline as a detected ellipse: most of the ellipse inside the hexagon, and
  // areas alike (a cap's polygon; an ellipse printed on a box's face is far smaller).
  const double hex_area = PolygonArea(h);
  for (uint32_t e = 0; e < g.reported_ellipse_count(); ++e) {  // not the cap candidates
    const Ellipse& el = g.ellipse(e);
    const double ell_area = std::numbers::pi * el.a * el.b;
    if (hex_area > options_.silhouette_ellipse_area * ell_area ||
        ell_area > options_.silhouette_ellipse_area * hex_area) {
      continue;
    }
    // Pulled in by the fit tolerance: a chord may cut the ellipse by a pixel.
    Ellipse pulled = el;
    pulled.a = std::max(0.0, el.a - kEllipseSlackPx);
    pulled.b = std::max(0.0, el.b - kEllipseSlackPx);
    int inside = 0;
    for (int k = 0; k < kEllipseSamples; ++k) {
      const double t = 2 * std::numbers::pi * k / kEllipseSamples;
      inside += Inside(h, EllipsePoint(pulled, t)) ? 1 : 0;
    }
    if (inside >= options_.silhouette_ellipse_inside * kEllipseSamples) return;
  }
  double support = 0;
  for (int i = 0; i < 6; ++i) {
    const double s = EdgeSupport(h[i], h[(i + 1) % 6]);
    if (s < options_.min_edge_support) return;
    support += s / 6;
  }
  // Alternate corners are V1..V3 (even or odd); C from the three faces' parallelograms.
  CubeGeometry best;
  double best_inner = -1;
  for (int odd = 0; odd < 2; ++odd) {
    const auto at = [&](int k) { return h[static_cast<std::size_t>((k + odd) % 6)]; };
    const Vec2 v1 = at(0), f12 = at(1), v2 = at(2), f23 = at(3), v3 = at(4), f31 = at(5);
    const Vec2 centre = ((v1 + v2 - f12) + (v2 + v3 - f23) + (v3 + v1 - f31)) * (1.0 / 3);
    const double inner =
        EdgeSupport(centre, v1) + EdgeSupport(centre, v2) + EdgeSupport(centre, v3);
    if (inner > best_inner) {
      best_inner = inner;
      best.v = {centre, v1, v2, v3, f12, f23, f31, Vec2{}};
    }
  }
  double parallelity, ratio;
  const bool valid = Measure(options_, best, parallelity, ratio);
  if (!valid || Duplicate(best, CubeKind::kSilhouette)) return;
  const double sig = 10.0 * support * 100.0 * std::exp(-angle_sum / (std::numbers::pi / 9));
  created.push_back(store_.Append(CubeKind::kSilhouette, best, {kNone, kNone, kNone}, kNone,
                                  parallelity, ratio, sig, valid));
}

bool CubeFormer::RunsOn(Vec2 a, Vec2 b) const {
  const Vec2 d = b - a;
  const double length = Norm(d);
  if (length <= 0) return false;
  const Vec2 u = d * (1.0 / length);
  const double from = kFoldExtensionSkipPx;
  const double to = from + std::max(options_.min_edge_px, options_.fold_extension * length);
  return EdgeSupport(b + u * from, b + u * to) >= options_.min_edge_support &&
         EdgeSupport(a - u * from, a - u * to) >= options_.min_edge_support;
}

double CubeFormer::FrontShading(const FlapGeometry& geo) const {
  const EdgeMapView& g = gradient_;
  if (g.gx == nullptr || g.gy == nullptr || g.state == nullptr) return -1;
  const int face = FaceDepth(geo, 0) >= FaceDepth(geo, 1) ? 0 : 1;
  const Vec2 u = Normalized(geo.inner[1] - geo.inner[0]);
  double along = 0, across = 0;
  int count = 0;
  for (const double f : kFrontShadingStations) {
    const Vec2 a = geo.inner[0] + (geo.outer[face][0] - geo.inner[0]) * f;
    const Vec2 b = geo.inner[1] + (geo.outer[face][1] - geo.inner[1]) * f;
    const double len = Distance(a, b);
    for (double t = 0.5 - kFrontShadingWidth / 2; t <= 0.5 + kFrontShadingWidth / 2;
         t += 1.0 / std::max(len, 1.0)) {
      const Vec2 p = a + (b - a) * t;
      const long px = RoundToPixel(p.x), py = RoundToPixel(p.y);
      if (px < 0 || py < 0 || px >= g.width || py >= g.height) continue;
      const std::size_t i = static_cast<std::size_t>(py) * static_cast<std::size_t>(g.width) +
                            static_cast<std::size_t>(px);
      if (g.state[i] == kEdgePixelState) continue;
      along += std::abs(g.gx[i] * u.x + g.gy[i] * u.y);
      across += std::abs(-g.gx[i] * u.y + g.gy[i] * u.x);
      ++count;
    }
  }
  return count > 0 ? std::max(along, across) / count : -1;
}

bool CubeFormer::FoldRunsOn(const RectangleStore& rects, const FlapStore& flaps, FlapId f) const {
  if (options_.fold_extension <= 0) return false;
  const FlapGeometry& geo = flaps.geometry(f);
  if (RunsOn(geo.inner[0], geo.inner[1])) return true;
  // The merged ends are means of two rectangles' corners, up to max_gap_fraction apart: each
  // rectangle's own side along the fold is tried too.
  for (int k = 0; k < 2; ++k) {
    const auto& corners = rects.corners(flaps.rectangle(f, k));
    Vec2 end[2];
    for (int e = 0; e < 2; ++e) {
      end[e] = corners[0];
      for (const Vec2& p : corners) {
        if (Distance(p, geo.inner[e]) < Distance(end[e], geo.inner[e])) end[e] = p;
      }
    }
    if (RunsOn(end[0], end[1])) return true;
  }
  return false;
}

double CubeFormer::EdgeSupport(Vec2 a, Vec2 b) const {
  if (edges_ == nullptr) return 0;
  int total = 0, covered = 0;
  ForEachSegmentPixel(a, b, [&](int x0, int y0) {
    ++total;
    bool hit = false;
    for (int yy = y0 - 1; yy <= y0 + 1 && !hit; ++yy) {
      for (int xx = x0 - 1; xx <= x0 + 1 && !hit; ++xx) {
        hit = xx >= 0 && yy >= 0 && xx < width_ && yy < height_ &&
              edges_[static_cast<std::size_t>(yy) * static_cast<std::size_t>(width_) +
                     static_cast<std::size_t>(xx)] != 0;
      }
    }
    covered += hit ? 1 : 0;
  });
  return total > 0 ? static_cast<double>(covered) / total : 0;
}

double CubeFormer::MergeTolerance(const RectangleStore& rects,
                                  const std::array<RectangleId, 3>& r) const {
  double min_side = 1e300;
  for (const RectangleId x : r) {
    const auto& q = rects.corners(x);
    for (int k = 0; k < 4; ++k) min_side = std::min(min_side, Distance(q[k], q[(k + 1) % 4]));
  }
  return std::max(options_.merge_min_px, options_.merge_fraction * min_side);
}

bool CubeFormer::Duplicate(const CubeGeometry& geo, CubeKind kind) const {
  Vec2 c{0, 0};
  for (int k = 1; k <= 6; ++k) c = c + geo.v[k] * (1.0 / 6);
  double r = 0;
  for (int k = 1; k <= 6; ++k) r = std::max(r, Distance(c, geo.v[k]));
  const double tol = std::max(options_.duplicate_min_px, options_.duplicate_fraction * r);
  for (uint32_t i = 0; i < store_.Size(); ++i) {
    if (Evidence(store_.kind(CubeId(i))) < Evidence(kind)) continue;
    const auto& v = store_.geometry(CubeId(i)).v;
    bool same = true;
    for (int k = 1; k <= 6 && same; ++k) {
      bool near = false;
      for (int q = 1; q <= 6 && !near; ++q) near = Distance(v[q], geo.v[k]) <= tol;
      same = near;
    }
    if (same) return true;
  }
  return false;
}

void CubeFormer::FromThreeRectangles(const RectangleStore& rects, const FlapStore& flaps,
                                     const std::array<uint32_t, 3>& flap_ids,
                                     const std::array<RectangleId, 3>& r,
                                     std::vector<CubeId>& created) {
  std::array<uint32_t, 3> key = {r[0].value, r[1].value, r[2].value};
  std::sort(key.begin(), key.end());
  const uint64_t h = (static_cast<uint64_t>(key[0]) * 0x9E3779B97F4A7C15ull) ^
                     (static_cast<uint64_t>(key[1]) * 0xBF58476D1CE4E5B9ull) ^
                     (static_cast<uint64_t>(key[2]) * 0x94D049BB133111EBull);
  if (!seen_.Insert(h)) return;
  const double tol = MergeTolerance(rects, r);
  struct Cluster {
    Vec2 sum;
    int n;
    uint8_t rects;  // bit per rectangle
    Vec2 mean() const { return sum * (1.0 / n); }
  };
  // At most 12 clusters: the 3 x 4 corners.
  std::array<Cluster, 12> cl;
  std::size_t n_cl = 0;
  for (int i = 0; i < 3; ++i) {
    for (const Vec2& p : rects.corners(r[i])) {
      int best = -1;
      double best_d = tol;
      for (std::size_t q = 0; q < n_cl; ++q) {
        if (cl[q].rects & (1u << i)) continue;
        const double d = Distance(cl[q].mean(), p);
        if (d <= best_d) {
          best_d = d;
          best = static_cast<int>(q);
        }
      }
      if (best < 0) {
        cl[n_cl++] = {p, 1, static_cast<uint8_t>(1u << i)};
      } else {
        cl[best].sum = cl[best].sum + p;
        ++cl[best].n;
        cl[best].rects = static_cast<uint8_t>(cl[best].rects | (1u << i));
      }
    }
  }
  if (n_cl != 7) return;
  // Faces: rect 0 = {C, V1, V2, F12}, rect 1 = {C, V2, V3, F23}, rect 2 = {C, V3, V1, F31}.
  CubeGeometry geo;
  int found = 0;
  for (std::size_t q = 0; q < n_cl; ++q) {
    const Cluster& c = cl[q];
    switch (c.rects) {
      case 0b111:
        geo.v[0] = c.mean();
        found |= 1 << 0;
        break;
      case 0b101:
        geo.v[1] = c.mean();
        found |= 1 << 1;
        break;
      case 0b011:
        geo.v[2] = c.mean();
        found |= 1 << 2;
        break;
      case 0b110:
        geo.v[3] = c.mean();
        found |= 1 << 3;
        break;
      case 0b001:
        geo.v[4] = c.mean();
        found |= 1 << 4;
        break;
      case 0b010:
        geo.v[5] = c.mean();
        found |= 1 << 5;
        break;
      case 0b100:
        geo.v[6] = c.mean();
        found |= 1 << 6;
        break;
      default:
        return;
    }
  }
  if (found != 0x7F) return;
  double parallelity, ratio;
  bool crossed = false;
  double flap_sig = 0;
  for (uint32_t f : flap_ids) {
    crossed = crossed || flaps.crossed(FlapId(f));
    flap_sig += flaps.sig(FlapId(f));
  }
  const bool valid = Measure(options_, geo, parallelity, ratio) && !crossed;
  const double sig = flap_sig / (2.0 * std::max(parallelity, options_.min_parallelity));
  if (Duplicate(geo, CubeKind::kThreeFlaps)) return;
  created.push_back(
      store_.Append(CubeKind::kThreeFlaps, geo, flap_ids, kNone, parallelity, ratio, sig, valid));
}

}  // namespace gestalt
