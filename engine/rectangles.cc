#include "engine/rectangles.h"

#include <algorithm>
#include <cmath>

#include "kernels/fast_math.h"

namespace gestalt {

namespace {
constexpr double kPi = 3.14159265358979323846;

}  // namespace

double RectangleParallelity(const std::array<Vec2, 4>& c, double scale_deg) {
  double phi[4];
  for (int k = 0; k < 4; ++k) {
    const Vec2 e = c[(k + 1) % 4] - c[k];
    phi[k] = std::atan2(e.y, e.x);
    if (phi[k] < 0) phi[k] += 2 * kPi;
  }
  const double deg = 180.0 / kPi;
  const double d0 = std::abs(std::abs(phi[0] - phi[2]) - kPi) * deg;
  const double d1 = std::abs(std::abs(phi[1] - phi[3]) - kPi) * deg;
  return 10.0 * std::exp(-std::min(d0, d1) / scale_deg) * 10.0 *
         std::exp(-std::max(d0, d1) / scale_deg);
}

RectangleId RectangleStore::Append(ClosureId closure, const std::array<Vec2, 4>& corners,
                                   const std::array<uint32_t, 4>& ljct, double parallelity,
                                   double support, bool crossed) {
  const RectangleId id(Size());
  closure_.push_back(closure);
  corners_.push_back(corners);
  ljct_.push_back(ljct);
  parallelity_.push_back(static_cast<float>(parallelity));
  support_.push_back(static_cast<float>(support));
  sig_.push_back(static_cast<float>(support * parallelity));
  Vec2 c{0, 0};
  for (const Vec2& p : corners) c = c + p * 0.25;
  centre_.push_back(c);
  double r = 1e300;
  for (int k = 0; k < 4; ++k) {
    r = std::min(r, Distance(c, (corners[k] + corners[(k + 1) % 4]) * 0.5));
  }
  inner_radius_.push_back(static_cast<float>(r));
  masked_by_.push_back(RectangleId::kInvalid);
  crossed_.push_back(crossed ? 1 : 0);
  MaskNew(id.value);
  return id;
}

void RectangleStore::Reserve(std::size_t n) {
  closure_.reserve(n);
  corners_.reserve(n);
  ljct_.reserve(n);
  for (auto* c : {&parallelity_, &support_, &sig_, &inner_radius_}) c->reserve(n);
  centre_.reserve(n);
  masked_by_.reserve(n);
  crossed_.reserve(n);
}

void RectangleStore::Clear() {
  closure_.clear();
  corners_.clear();
  ljct_.clear();
  parallelity_.clear();
  support_.clear();
  sig_.clear();
  centre_.clear();
  inner_radius_.clear();
  masked_by_.clear();
  crossed_.clear();
}

void RectangleStore::MaskNew(uint32_t k) {
  const auto stronger = [&](uint32_t a, uint32_t b) {  // does a outrank b?
    return sig_[a] > sig_[b];
  };
  const auto masks = [&](uint32_t j, uint32_t i) {  // j masks i?
    return stronger(j, i) && Distance(centre_[j], centre_[i]) < inner_radius_[i];
  };
  for (uint32_t i = 0; i < k; ++i) {
    if (masks(k, i) && (masked_by_[i] == RectangleId::kInvalid || stronger(k, masked_by_[i]))) {
      masked_by_[i] = k;
    }
    if (masks(i, k) && (masked_by_[k] == RectangleId::kInvalid || stronger(i, masked_by_[k]))) {
      masked_by_[k] = i;
    }
  }
}

void RectangleFormer::Prepare(int width, int height, const RectangleOptions& options) {
  options_ = options;
  store_.Clear();
  seen_.Clear();
  if (width != width_ || height != height_) {
    width_ = width;
    height_ = height;
    mark_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0u);
    stamp_ = 0;
  }
}

void RectangleFormer::Reserve(uint32_t rectangles, uint32_t keys, uint32_t closure_lines) {
  store_.Reserve(rectangles);
  seen_.Reserve(keys);
  corners_.reserve(closure_lines);
  order_.reserve(closure_lines);
}

void RectangleFormer::OnClosure(const LineGrouper& g, const ClosureStore& closures, ClosureId c,
                                std::vector<RectangleId>& created) {
  created.clear();
  const int n_l = closures.l_junctions(c);
  if (n_l < 4) return;
  const LJunctionStore& lj = g.l_junctions();
  std::vector<Corner>& corners = corners_;
  corners.clear();
  for (uint32_t k = 0; k < closures.size(c); ++k) {
    const ClosureStep& st = closures.step(c, k);
    if (st.junction_type != JunctionType::kL) continue;
    const LJunctionId j(st.junction);
    const Vec2 dl = ArmDirection(g.lines(), lj.line(j, 0).value, lj.end(j, 0));
    const Vec2 dr = ArmDirection(g.lines(), lj.line(j, 1).value, lj.end(j, 1));
    corners.push_back(
        {{lj.x(j), lj.y(j)}, st.junction, std::acos(std::clamp(Dot(dl, dr), -1.0, 1.0))});
  }
  // The polygon of all L corners must be convex (closures turn one way; this also checks
  // the corner points, which lie off the lines).
  const std::size_t n = corners.size();
  int sign = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double z = Cross(corners[(k + 1) % n].p - corners[k].p,
                           corners[(k + 2) % n].p - corners[(k + 1) % n].p);
    const int s = z > 0 ? 1 : (z < 0 ? -1 : 0);
    if (s == 0) continue;
    if (sign != 0 && s != sign) return;
    sign = s;
  }
  if (n > 4) {
    // The 4 sharpest corners, kept in closure order.
    std::vector<std::size_t>& order = order_;
    order.resize(n);
    for (std::size_t k = 0; k < n; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return corners[a].angle != corners[b].angle ? corners[a].angle < corners[b].angle : a < b;
    });
    order.resize(4);
    double sum = 0;
    for (std::size_t k : order) sum += corners[k].angle;
    if (std::abs(2 * kPi - sum) > options_.max_angle_sum_error) return;
    std::sort(order.begin(), order.end());
    // In place (order[q] >= q): swapping in another buffer would trade capacities.
    for (std::size_t q = 0; q < 4; ++q) corners[q] = corners[order[q]];
    corners.resize(4);
  }
  if (options_.max_side_angle < kPi / 2) {
    // Straight sides: every sizeable line between corners j and j + 1 runs along that side.
    std::size_t first = 0;
    while (first < closures.size(c) &&
           !(closures.step(c, static_cast<uint32_t>(first)).junction_type == JunctionType::kL &&
             closures.step(c, static_cast<uint32_t>(first)).junction == corners[0].id)) {
      ++first;
    }
    const std::size_t n_steps = closures.size(c);
    int side = -1;
    for (std::size_t q = 0; q < n_steps; ++q) {
      const ClosureStep& st = closures.step(c, static_cast<uint32_t>((first + q) % n_steps));
      if (side < 3 && st.junction_type == JunctionType::kL &&
          st.junction == corners[static_cast<std::size_t>(side + 1)].id) {
        ++side;
      }
      const Vec2 a = corners[static_cast<std::size_t>(side)].p;
      const Vec2 b = corners[static_cast<std::size_t>((side + 1) % 4)].p;
      const LineId l(st.line);
      if (l.value >= g.lines().Size()) continue;
      const Vec2 d{g.lines().x2(l) - g.lines().x1(l), g.lines().y2(l) - g.lines().y1(l)};
      if (Norm(d) < options_.side_line_fraction * Distance(a, b)) continue;
      if (UndirectedAngle(d, b - a) > options_.max_side_angle) return;
    }
  }
  std::array<Vec2, 4> quad;
  std::array<uint32_t, 4> ids;
  for (int k = 0; k < 4; ++k) {
    quad[k] = corners[k].p;
    ids[k] = corners[k].id;
  }
  if (PolygonArea(quad) < 0) {
    std::reverse(quad.begin(), quad.end());
    std::reverse(ids.begin(), ids.end());
  }
  for (int k = 0; k < 4; ++k) {
    if (Distance(quad[k], quad[(k + 1) % 4]) < options_.min_side_px) return;
  }
  const double parallelity = RectangleParallelity(quad, options_.parallelity_scale_deg);
  if (parallelity <= options_.min_parallelity) return;
  std::array<uint32_t, 4> key = ids;
  std::sort(key.begin(), key.end());
  const uint64_t h = (static_cast<uint64_t>(key[0]) * 0x9E3779B97F4A7C15ull) ^
                     (static_cast<uint64_t>(key[1]) * 0xBF58476D1CE4E5B9ull) ^
                     (static_cast<uint64_t>(key[2]) * 0x94D049BB133111EBull) ^
                     (static_cast<uint64_t>(key[3]) * 0xD6E8FEB86659FD93ull);
  if (!seen_.Insert(h)) return;
  if (Duplicate(quad)) return;
  const double support = Support(g, closures, c, quad);
  if (support < options_.min_support) return;
  const bool crossed = options_.crossings && Crossed(g, quad);
  created.push_back(store_.Append(c, quad, ids, parallelity, support, crossed));
}

bool RectangleFormer::Crossed(const LineGrouper& g, const std::array<Vec2, 4>& quad) const {
  double x0 = quad[0].x, x1 = quad[0].x, y0 = quad[0].y, y1 = quad[0].y;
  for (const Vec2& p : quad) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const LineStore& lines = g.lines();
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const LineId id(i);
    const Vec2 a{lines.x1(id), lines.y1(id)}, b{lines.x2(id), lines.y2(id)};
    if (std::max(a.x, b.x) < x0 || std::min(a.x, b.x) > x1 || std::max(a.y, b.y) < y0 ||
        std::min(a.y, b.y) > y1) {
      continue;
    }
    if (CrossesRectangle(quad, a, b, options_)) return true;
  }
  return false;
}

bool CrossesRectangle(const std::array<Vec2, 4>& quad, Vec2 a, Vec2 b,
                      const RectangleOptions& options) {
  constexpr double kMinSpanPx = 3;  // a narrower face has no room for a crossing
  constexpr double kMinSidePx = 3;  // a crossing line keeps this far from the sides
  const Vec2 d = b - a;
  const double len = Hypot(d.x, d.y);
  if (len < 1) return false;
  const double min_cos = std::cos(options.crossing_max_angle);
  for (int k = 0; k < 2; ++k) {
    // Sides S = q[k] q[k+1] and S' = q[k+3] q[k+2]; the other two run from S to S'.
    const Vec2 s0 = quad[k], s1 = quad[(k + 1) % 4], t0 = quad[(k + 3) % 4], t1 = quad[(k + 2) % 4];
    const Vec2 u = Normalized(s1 - s0);
    Vec2 n{-u.y, u.x};
    const Vec2 w = (t0 + t1) * 0.5 - (s0 + s1) * 0.5;
    if (Dot(w, n) < 0) n = n * -1.0;
    const double span = Dot(w, n);
    if (span < kMinSpanPx) continue;
    const Vec2 side = t0 - s0;
    const double side_len = Hypot(side.x, side.y);
    if (side_len <= 0) continue;
    const double c = std::min(1.0, std::abs(Dot(d, side)) / (len * side_len));
    if (c < min_cos) continue;  // more than crossing_max_angle off the side
    const double ha = Dot(a - s0, n), hb = Dot(b - s0, n);
    const double lo = std::max(0.0, std::min(ha, hb)), hi = std::min(span, std::max(ha, hb));
    if (hi - lo < options.crossing_min_cover * span) continue;
    // Across: where the line's midpoint lies between the two other sides, at its height.
    const Vec2 m = (a + b) * 0.5;
    const double f = Dot(m - s0, n) / span;
    const Vec2 l0 = s0 + (t0 - s0) * f, l1 = s1 + (t1 - s1) * f;
    const double width = Distance(l0, l1);
    if (width <= 0) continue;
    const double x = Dot(m - l0, l1 - l0) / width;
    if (x >= options.crossing_margin * width && x <= (1 - options.crossing_margin) * width &&
        x >= kMinSidePx && width - x >= kMinSidePx) {
      return true;
    }
  }
  return false;
}

bool RectangleFormer::Duplicate(const std::array<Vec2, 4>& quad) const {
  double side = 1e300;
  for (int k = 0; k < 4; ++k) side = std::min(side, Distance(quad[k], quad[(k + 1) % 4]));
  const double tol = std::max(options_.duplicate_min_px, options_.duplicate_fraction * side);
  Vec2 c{0, 0};
  for (const Vec2& p : quad) c = c + p * 0.25;
  for (uint32_t i = 0; i < store_.Size(); ++i) {
    // Cheap reject on the centres first (equal corners within tol => centres within tol).
    if (Distance(store_.centre_[i], c) > tol) continue;
    const auto& q = store_.corners_[i];
    for (int rot = 0; rot < 4; ++rot) {
      bool same = true;
      for (int k = 0; k < 4 && same; ++k) same = Distance(q[(k + rot) % 4], quad[k]) <= tol;
      if (same) return true;
    }
  }
  return false;
}

double RectangleFormer::Support(const LineGrouper& g, const ClosureStore& closures, ClosureId c,
                                const std::array<Vec2, 4>& corners) {
  if (mark_.empty()) return 0;
  if (stamp_ > 0xFFFFFFF0u) {
    std::fill(mark_.begin(), mark_.end(), 0u);
    stamp_ = 0;
  }
  const uint32_t outline = ++stamp_;  // pixel on the outline
  const uint32_t covered = ++stamp_;  // outline pixel already covered by an edgel
  const auto at = [&](int x, int y) -> uint32_t* {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return nullptr;
    return &mark_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                  static_cast<std::size_t>(x)];
  };
  int mass = 0;
  for (int k = 0; k < 4; ++k) {
    ForEachSegmentPixel(corners[k], corners[(k + 1) % 4], [&](int x, int y) {
      if (uint32_t* m = at(x, y); m != nullptr && *m != outline) {
        *m = outline;
        ++mass;
      }
    });
  }
  if (mass == 0) return 0;
  const auto xs = g.segments().x();
  const auto ys = g.segments().y();
  int hits = 0;
  static constexpr int kNx[5] = {0, 1, -1, 0, 0}, kNy[5] = {0, 0, 0, 1, -1};
  for (uint32_t k = 0; k < closures.size(c); ++k) {
    const LineId line(closures.step(c, k).line);
    if (line.value >= g.lines().Size()) continue;
    for (uint32_t e = g.lines().first_edgel(line); e <= g.lines().last_edgel(line); ++e) {
      const int x = static_cast<int>(std::lround(xs[e])), y = static_cast<int>(std::lround(ys[e]));
      for (int q = 0; q < 5; ++q) {
        uint32_t* m = at(x + kNx[q], y + kNy[q]);
        if (m != nullptr && *m == outline) {
          *m = covered;
          ++hits;
          break;
        }
      }
    }
  }
  return 10.0 * hits / mass;
}

}  // namespace gestalt
