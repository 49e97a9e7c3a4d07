#include "engine/line_grouping.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "engine/ext_ellipses.h"
#include "kernels/edges.h"
#include "kernels/fast_math.h"
#include "kernels/lines.h"

namespace gestalt {
namespace {

constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr double kPi = 3.14159265358979323846;
// Reference 4.4: sig = max(-ln acc, 1e-6); a zero angle is replaced by 0.0015625 rad.
constexpr double kMinSig = 1e-6;
constexpr double kMinAngle = 0.0015625;
// CreateT's ordinary junction: the corner from the end tangents may differ from the pole
// tangent's meeting with the bar line (which is under min_bar_px from the bar's end) by the
// lines' fitting noise, a fraction of a pixel.
constexpr double kBarBehindSlackPx = 0.5;
// Integer direction resolution of search lines: directions are scaled to this many units
// before Bresenham, so a search line follows its float direction to 1/1024 rad.
constexpr double kDirectionScale = 1024.0;
// Side greys (reference 3, side colours): kSideSamples samples over the middle half of the
// line; from each, a walk along the normal from kSideStartPx out (past the 5 x 5 gradient's
// blur of the edge itself) to the first edge pixel, at most kSideReachPx, and the grey at the
// walk's midpoint. The reference walks up to the line's length; 8 px keeps the cost at most
// 16 x 2 x 7 reads per line and the grey that of the region next to the line.
constexpr int kSideSamples = 16;
constexpr int kSideStartPx = 2;
constexpr int kSideReachPx = 8;
// f_col on grey levels: the chance that a uniformly random grey lies within col of a given
// one, 2 col / 256, col at least one grey level (the reference: (4/3) pi col^3 / 256^3 for
// RGB colours, col at least sqrt(3), a difference of 1 in each channel).
constexpr double kGreyLevels = 256.0;
constexpr float kUnmeasured = -2.0f;  // side_grey_: not measured yet (-1: nothing to measure)

double Cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

SearchKind TangentKind(int end) {
  return end == 0 ? SearchKind::kTangentStart : SearchKind::kTangentEnd;
}
SearchKind NormalKind(int end, int side) {
  if (side == 0) return end == 0 ? SearchKind::kNormalLeftStart : SearchKind::kNormalLeftEnd;
  return end == 0 ? SearchKind::kNormalRightStart : SearchKind::kNormalRightEnd;
}

}  // namespace

Status LineGroupingOptions::Validate() const {
  if (!(collinear_angle > 0 && collinear_angle < kPi / 2))
    return InvalidArgument("collinear_angle must be in (0, pi/2)");
  if (!(min_bar_px >= 0)) return InvalidArgument("min_bar_px must be >= 0");
  if (!(max_behind_px >= 0)) return InvalidArgument("max_behind_px must be >= 0");
  if (!(normal_length_factor > 0)) return InvalidArgument("normal_length_factor must be > 0");
  if (max_hops < 0) return InvalidArgument("max_hops must be >= 0");
  // 1000: a normal would grow once in a thousand cycles of its end, far past any useful odds.
  if (tangent_odds < 0 || tangent_odds > 1000)
    return InvalidArgument("tangent_odds must be in [0, 1000]");
  if (!(ellipse_line_factor > 0)) return InvalidArgument("ellipse_line_factor must be > 0");
  if (!(min_ejunction_angle >= 0 && min_ejunction_angle < kPi / 2))
    return InvalidArgument("min_ejunction_angle must be in [0, pi/2)");
  if (!(max_ejunction_gap >= 0) || !(max_ejunction_behind >= 0))
    return InvalidArgument("max_ejunction_gap and max_ejunction_behind must be >= 0");
  if (!(min_apex_angle > 0 && min_apex_angle < collinear_angle))
    return InvalidArgument("min_apex_angle must be in (0, collinear_angle)");
  if (!(min_apex_gap_px >= 0) || !(max_apex_gap >= 0))
    return InvalidArgument("min_apex_gap_px and max_apex_gap must be >= 0");
  if (!(min_grey_factor >= 0 && min_grey_factor <= 1))
    return InvalidArgument("min_grey_factor must be in [0, 1]");
  return Status::Ok();
}

const char* StopReasonName(StopReason r) {
  switch (r) {
    case StopReason::kTime:
      return "time";
    case StopReason::kCycles:
      return "cycles";
    case StopReason::kExhausted:
      return "exhausted";
  }
  return "?";
}

void LineGrouper::Prepare(const LineStore& lines, const EdgeSegmentStore& segments,
                          const LowLevelSummary& low_level, const LineGroupingOptions& options,
                          const EllipseStore* ellipses, const EdgeMapView* image) {
  options_ = options;
  image_ = image != nullptr ? *image : EdgeMapView{};
  segments_ = &segments;
  width_ = low_level.width;
  height_ = low_level.height;
  area_ = std::max(1.0, static_cast<double>(width_) * height_);
  p_e_ = low_level.p_e;
  summary_ = LineGroupingSummary{};
  // SplitMix64 of the seed: a well-mixed, platform-independent starting state.
  rng_state_ = options.seed;
  // The ellipses' stream: another SplitMix64 start, so that the lines' stream is untouched.
  ellipse_rng_state_ = options.seed ^ 0xE111F5E5u;
  ellipse_stream_ = false;

  // Our own copy: T-junctions split lines, one piece per T, at most one T per line end.
  const uint32_t n = lines.Size();
  lines_.Reserve(3 * static_cast<std::size_t>(n) + 16);
  lines_.Clear();
  for (uint32_t i = 0; i < n; ++i) {
    const LineId id(i);
    const LineId c = lines_.Append(lines.segment(id), lines.first_edgel(id), lines.last_edgel(id));
    lines_.SetGeometry(c, lines.x1(id), lines.y1(id), lines.x2(id), lines.y2(id));
    lines_.set_significance(c, lines.significance(id));
  }
  // Measured when a line first takes part in a junction: most lines of a short budget never do.
  side_grey_.reserve(2 * (3 * static_cast<std::size_t>(n) + 16));
  side_grey_.assign(2 * static_cast<std::size_t>(n), kUnmeasured);
  original_.resize(n);
  std::iota(original_.begin(), original_.end(), 0u);
  next_piece_.assign(n, kNone);
  rank_.resize(n);
  std::iota(rank_.begin(), rank_.end(), 0u);
  // Most significant first, ties by id: the order of a stable sort, without the temporary
  // buffer std::stable_sort allocates.
  std::sort(rank_.begin(), rank_.end(), [&](uint32_t a, uint32_t b) {
    const float sa = lines.significance(LineId(a)), sb = lines.significance(LineId(b));
    return sa != sb ? sa > sb : a < b;
  });
  active_ = n;
  growing_.assign(n, static_cast<uint8_t>(kSearchLinesPerLine - 1));

  coll_.Clear();
  ljct_.Clear();
  tjct_.Clear();
  apex_.Clear();
  apex_head_.assign(n, kNone);
  apex_next_.clear();
  links_.Clear();
  links_.Reserve(4 * static_cast<std::size_t>(n) + 16, 16 * static_cast<std::size_t>(n) + 16);
  links_.GrowTo(n);
  hits_.clear();
  hits_.reserve(64);
  peak_hits_ = 0;

  // The unmasked ellipses, best first (the store's order).
  ellipses_.clear();
  ellipse_ids_.clear();
  ellipse_scores_.clear();
  ellipse_flags_.clear();
  reported_ellipses_ = 0;
  if (ellipses != nullptr) {
    // The store ranks every reported ellipse before the cap candidates, so the first
    // reported_ellipses_ registered ones are the reported ones, in the order of the JSON.
    for (uint32_t k = 0; k < ellipses->Size(); ++k) {
      const EllipseId id(k);
      if (ellipses->masked_by(id).valid()) continue;
      GESTALT_CHECK(ellipses->cap_only(id) || reported_ellipses_ == ellipses_.size());
      ellipses_.push_back(ellipses->ellipse(id));
      ellipse_ids_.push_back(id);
      ellipse_scores_.push_back(ellipses->score(id));
      ellipse_flags_.push_back(static_cast<uint8_t>((ellipses->cap_only(id) ? kEllipseCapOnly : 0) |
                                                    (ellipses->strip(id) ? kEllipseStrip : 0)));
      if (!ellipses->cap_only(id)) ++reported_ellipses_;
    }
  }
  const auto n_ell = static_cast<uint32_t>(ellipses_.size());
  ejct_.Reset(n, n_ell);

  // Search lines: 7 per line, in SearchKind order, ids 7 i .. 7 i + 6 (reference 3.3), then 4
  // per ellipse, ids ellipse_base_ + 4 e + (kind - kEllipseOuterLeft).
  search_.Clear();
  ellipse_base_ = n * kSearchLinesPerLine;
  search_.Reserve(static_cast<std::size_t>(ellipse_base_) + 4 * static_cast<std::size_t>(n_ell));
  index_.Prepare(width_, height_, ellipse_base_ + 4 * n_ell);
  const double border = Hypot(static_cast<double>(width_), static_cast<double>(height_)) + 2;
  for (uint32_t i = 0; i < n; ++i) {
    const Vec p0 = Point(i, 0), p1 = Point(i, 1), d = Dir(i);
    const auto ix = [](double v) { return static_cast<int32_t>(std::lround(v)); };
    const int32_t dx = ix(d.x * kDirectionScale), dy = ix(d.y * kDirectionScale);
    const double len = lines_.length(LineId(i));
    // E: from START to END, drawn whole now, without looking for hits (reference 3.2).
    const int32_t sx = ix(p0.x), sy = ix(p0.y), ex = ix(p1.x), ey = ix(p1.y);
    const DenseLine edge = DenseLine::Make(sx, sy, ex - sx, ey - sy);
    const int32_t edge_len = std::max(std::abs(ex - sx), std::abs(ey - sy)) + 1;
    const SearchLineId e = search_.Append(OwnerType::kLine, i, SearchKind::kEdge, edge, edge_len);
    for (int32_t k = 0; k < edge_len; ++k) {
      int32_t xs[2], ys[2];
      const int n_px = edge.StepPixels(k, xs, ys);
      for (int q = 0; q < n_px; ++q) {
        if (xs[q] >= 0 && ys[q] >= 0 && xs[q] < width_ && ys[q] < height_) {
          index_.Record(search_, e, xs[q], ys[q]);
        }
      }
    }
    search_.set_drawn(e, edge_len);
    // Tangents run to the image border (L0/L1 length 1000); the Bresenham step clips them.
    const int32_t far = static_cast<int32_t>(border);
    const auto normal_len =
        static_cast<int32_t>(std::max(1.0, std::ceil(options_.normal_length_factor * len)));
    search_.Append(OwnerType::kLine, i, SearchKind::kTangentStart,
                   DenseLine::Make(sx, sy, -dx, -dy), far);
    search_.Append(OwnerType::kLine, i, SearchKind::kTangentEnd, DenseLine::Make(ex, ey, dx, dy),
                   far);
    // Left normal (-dy, dx), right normal (dy, -dx) (engine/search_lines.h).
    search_.Append(OwnerType::kLine, i, SearchKind::kNormalLeftStart,
                   DenseLine::Make(sx, sy, -dy, dx), normal_len);
    search_.Append(OwnerType::kLine, i, SearchKind::kNormalLeftEnd,
                   DenseLine::Make(ex, ey, -dy, dx), normal_len);
    search_.Append(OwnerType::kLine, i, SearchKind::kNormalRightStart,
                   DenseLine::Make(sx, sy, dy, -dx), normal_len);
    search_.Append(OwnerType::kLine, i, SearchKind::kNormalRightEnd,
                   DenseLine::Make(ex, ey, dy, -dx), normal_len);
  }
  summary_.growable = n * (kSearchLinesPerLine - 1);
  // Ellipse search lines (reference 3.3): along the major axis at each vertex, outward and
  // inward, ellipse_line_factor x a long.
  ellipse_rank_.resize(n_ell);
  std::iota(ellipse_rank_.begin(), ellipse_rank_.end(), 0u);
  active_ellipses_ = n_ell;
  ellipse_growing_.assign(n_ell, 4);
  for (uint32_t e = 0; e < n_ell; ++e) {
    const Ellipse& el = ellipses_[e];
    const double ux = std::cos(el.angle), uy = std::sin(el.angle);
    const auto ix = [](double v) { return static_cast<int32_t>(std::lround(v)); };
    const int32_t dx = ix(ux * kDirectionScale), dy = ix(uy * kDirectionScale);
    const int32_t lx = ix(el.cx - el.a * ux), ly = ix(el.cy - el.a * uy);
    const int32_t rx = ix(el.cx + el.a * ux), ry = ix(el.cy + el.a * uy);
    const auto len =
        static_cast<int32_t>(std::max(1.0, std::ceil(options_.ellipse_line_factor * el.a)));
    search_.Append(OwnerType::kEllipse, e, SearchKind::kEllipseOuterLeft,
                   DenseLine::Make(lx, ly, -dx, -dy), len);
    search_.Append(OwnerType::kEllipse, e, SearchKind::kEllipseOuterRight,
                   DenseLine::Make(rx, ry, dx, dy), len);
    search_.Append(OwnerType::kEllipse, e, SearchKind::kEllipseInnerLeft,
                   DenseLine::Make(lx, ly, dx, dy), len);
    search_.Append(OwnerType::kEllipse, e, SearchKind::kEllipseInnerRight,
                   DenseLine::Make(rx, ry, -dx, -dy), len);
    summary_.growable += 4;
  }
  summary_.search_lines = search_.Size();
  summary_.lines = n;
  summary_.ellipses = n_ell;
  summary_.index_bytes = index_.MemoryBytes();
}

void LineGrouper::Reserve(const LineGroupingCapacity& c) {
  const std::size_t n = c.lines;
  const std::size_t pieces = std::max<std::size_t>(c.line_pieces, n);
  // The reservations Prepare() makes for a frame of n lines, so that they find room.
  lines_.Reserve(std::max(3 * n + 16, pieces));
  side_grey_.reserve(2 * std::max(3 * n + 16, pieces));
  original_.reserve(pieces);
  next_piece_.reserve(pieces);
  rank_.reserve(n);
  growing_.reserve(n);
  links_.Reserve(std::max(2 * pieces, 4 * n + 16),
                 std::max<std::size_t>(c.line_end_links, 16 * n + 16));
  coll_.Reserve(c.collinearities);
  ljct_.Reserve(c.l_junctions);
  tjct_.Reserve(c.t_junctions);
  hits_.reserve(std::max<std::size_t>(64, c.step_hits));
  const auto search_lines = static_cast<uint32_t>(n * kSearchLinesPerLine + 4 * c.ellipses);
  search_.Reserve(search_lines);
  ellipses_.reserve(c.ellipses);
  ellipse_ids_.reserve(c.ellipses);
  ellipse_scores_.reserve(c.ellipses);
  ellipse_flags_.reserve(c.ellipses);
  ellipse_rank_.reserve(c.ellipses);
  ellipse_growing_.reserve(c.ellipses);
  ejct_.Reserve(c.e_junctions, n, c.ellipses);
  apex_.Reserve(c.apexes);
  apex_head_.reserve(n);
  apex_next_.reserve(2 * static_cast<std::size_t>(c.apexes));
  index_.Reserve(search_lines, c.overflow_words);
}

LineGroupingCapacity LineGrouper::Used() const {
  LineGroupingCapacity c;
  c.lines = static_cast<uint32_t>(rank_.size());
  c.line_pieces = lines_.Size();
  c.collinearities = coll_.Size();
  c.l_junctions = ljct_.Size();
  c.t_junctions = tjct_.Size();
  c.e_junctions = ejct_.Size();
  c.apexes = apex_.Size();
  c.ellipses = static_cast<uint32_t>(ellipses_.size());
  c.line_end_links = links_.LinkCount();
  c.step_hits = static_cast<uint32_t>(peak_hits_);
  c.overflow_words = static_cast<uint32_t>(index_.overflow_words());
  return c;
}

LineGrouper::Vec LineGrouper::Point(uint32_t line, int end) const {
  const LineId id(line);
  return end == 0 ? Vec{lines_.x1(id), lines_.y1(id)} : Vec{lines_.x2(id), lines_.y2(id)};
}

LineGrouper::Vec LineGrouper::Dir(uint32_t line) const {
  const LineId id(line);
  const double dx = lines_.x2(id) - lines_.x1(id), dy = lines_.y2(id) - lines_.y1(id);
  const double len = std::max(1e-9, Hypot(dx, dy));
  return {dx / len, dy / len};
}

LineGrouper::Vec LineGrouper::Tangent(uint32_t line, int end) const {
  const Vec d = Dir(line);
  return end == 0 ? Vec{-d.x, -d.y} : d;
}

uint32_t LineGrouper::PieceAt(uint32_t original, int end) const {
  uint32_t p = original;
  if (end == 1) {
    while (next_piece_[p] != kNone) p = next_piece_[p];
  }
  return p;
}

// --- growth policy (reference 3.4, GROW_SMART) ---

uint64_t LineGrouper::NextRandom() {
  // SplitMix64: tiny, fast and identical on every platform (std distributions are not).
  uint64_t& state = ellipse_stream_ ? ellipse_rng_state_ : rng_state_;
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double LineGrouper::Uniform() { return static_cast<double>(NextRandom() >> 11) * 0x1.0p-53; }

uint32_t LineGrouper::UniformInt(uint32_t n) {
  return n == 0 ? 0 : static_cast<uint32_t>(Uniform() * n);
}

uint32_t LineGrouper::ExpSelect(uint32_t max) {
  // Exponential with lambda = 4.6 / max: 99 % of draws land in [0, max]; redraw the rest.
  if (max == 0) return 0;
  const double lambda = 4.6 / max;
  for (;;) {
    const double x = -std::log(1.0 - Uniform()) / lambda;
    if (x < max + 1.0) return static_cast<uint32_t>(x);
  }
}

int LineGrouper::ChooseEnd(uint32_t original) {
  const uint32_t s = PieceAt(original, 0), e = PieceAt(original, 1);
  const auto count = [&](uint32_t line, int end, int other_end_line_t) {
    const int n = 1 + links_.collinearities(line, end) + links_.l_junctions(line, end, 0) +
                  links_.l_junctions(line, end, 1) - 2 * (links_.has_t(line, end) ? 1 : 0) +
                  other_end_line_t;
    return std::max(1, n);
  };
  const int ns = count(s, 0, links_.has_t(e, 1) ? 1 : 0);
  const int ne = count(e, 1, links_.has_t(s, 0) ? 1 : 0);
  // P(END) = n_s / (n_s + n_e): the end with fewer junctions so far is preferred.
  return static_cast<int>(UniformInt(static_cast<uint32_t>(ns + ne))) < ns ? 1 : 0;
}

void LineGrouper::FollowEnd(uint32_t& original, int& end) {
  const uint32_t start = original;
  for (int hop = 0; hop < options_.max_hops; ++hop) {
    const uint32_t piece = PieceAt(original, end);
    const int nc = links_.collinearities(piece, end);
    const int nl = links_.l_junctions(piece, end, 0) + links_.l_junctions(piece, end, 1);
    if (nc + nl == 0) return;
    const int nt = links_.has_t(piece, end) ? 1 : 0;
    const int n_self = 1 + nt;
    const int n_hop = std::max(0, nc + nl - 2 * nt);
    if (n_hop == 0 ||
        static_cast<int>(UniformInt(static_cast<uint32_t>(n_self + n_hop))) < n_self) {
      return;
    }
    // Hop: one of the collinearities / L-junctions at this end, uniformly, then continue from
    // the partner's opposite end.
    uint32_t pick = UniformInt(static_cast<uint32_t>(nc + nl));
    uint32_t partner = kNone;
    int partner_end = 0;
    for (uint32_t i = links_.head(piece, end); i != LineEndLinks::kNone; i = links_.link(i).next) {
      const auto& l = links_.link(i);
      if (l.type == JunctionType::kT) continue;
      if (pick-- == 0) {
        partner = l.partner;
        partner_end = l.partner_end;
        break;
      }
    }
    if (partner == kNone) return;
    const uint32_t next = original_[partner];
    // A partner with nothing left to grow is no place to go: extend this end instead.
    if (growing_[next] == 0) return;
    if (next == start) {
      // Back at the start line: continue from a random line and end instead.
      original = rank_[UniformInt(active_)];
      end = static_cast<int>(UniformInt(2));
      continue;
    }
    original = next;
    end = 1 - partner_end;
  }
}

void LineGrouper::Cycle() {
  if (active_ellipses_ > 0) {
    // Reference 3.4 step 1: an ellipse with odds #ellipses : #lines (of those still growing),
    // drawn from the ellipses' own stream.
    ellipse_stream_ = true;
    const bool ellipse = active_ == 0 || Uniform() * (active_ + active_ellipses_) >= active_;
    if (ellipse) EllipseCycle();
    ellipse_stream_ = false;
    if (ellipse) return;
  }
  uint32_t original = rank_[ExpSelect(active_ - 1)];
  int end = ChooseEnd(original);
  FollowEnd(original, end);
  // ExtendEnd: the tangent with odds t : 1 against the two normals together, t = tangent_odds
  // (reference: 1) + [T here].
  const uint32_t piece = PieceAt(original, end);
  const int t = options_.tangent_odds + (links_.has_t(piece, end) ? 1 : 0);
  SearchKind order[3];
  if (static_cast<int>(UniformInt(static_cast<uint32_t>(t + 1))) < t) {
    order[0] = TangentKind(end);
    const int side = static_cast<int>(UniformInt(2));
    order[1] = NormalKind(end, side);
    order[2] = NormalKind(end, 1 - side);
  } else {
    const int side = static_cast<int>(UniformInt(2));
    order[0] = NormalKind(end, side);
    order[1] = TangentKind(end);
    order[2] = NormalKind(end, 1 - side);
  }
  // The chosen search line, or the next one of this end that can still grow (the reference
  // wastes the cycle instead), then the other end's.
  for (const SearchKind k : order) {
    const SearchLineId id(original * kSearchLinesPerLine + static_cast<uint32_t>(k));
    if (search_.CanGrow(id)) {
      Grow(id);
      return;
    }
  }
  const SearchKind others[3] = {TangentKind(1 - end), NormalKind(1 - end, 0),
                                NormalKind(1 - end, 1)};
  for (const SearchKind k : others) {
    const SearchLineId id(original * kSearchLinesPerLine + static_cast<uint32_t>(k));
    if (search_.CanGrow(id)) {
      Grow(id);
      return;
    }
  }
  // Nothing left to grow on this line: it leaves the ranking, so later cycles are not spent
  // on it (ExpSelect then ranges over the lines still growing).
  ++summary_.idle_cycles;
  const auto it = std::find(rank_.begin(), rank_.begin() + active_, original);
  if (it != rank_.begin() + active_) {
    std::rotate(it, it + 1, rank_.begin() + active_);
    --active_;
  }
}

void LineGrouper::EllipseCycle() {
  const uint32_t e = ellipse_rank_[ExpSelect(active_ellipses_ - 1)];
  // Reference 3.4 step 6 with quirk 1 fixed: P(LEFT) = n_r / (n_l + n_r), the vertex with
  // fewer E-junctions preferred as for line ends; then inner or outer with equal chance.
  const int n_l = 1 + ejct_.count(e, 0), n_r = 1 + ejct_.count(e, 1);
  const int vertex = static_cast<int>(UniformInt(static_cast<uint32_t>(n_l + n_r))) < n_r ? 0 : 1;
  const int inner = static_cast<int>(UniformInt(2));
  // Kind offsets from kEllipseOuterLeft: outer L 0, outer R 1, inner L 2, inner R 3.
  const int order[4][2] = {
      {vertex, inner}, {vertex, 1 - inner}, {1 - vertex, inner}, {1 - vertex, 1 - inner}};
  for (const auto& o : order) {
    const SearchLineId id(ellipse_base_ + 4 * e + static_cast<uint32_t>(2 * o[1] + o[0]));
    if (search_.CanGrow(id)) {
      Grow(id);  // draws no random numbers
      return;
    }
  }
  ++summary_.idle_cycles;
  const auto it = std::find(ellipse_rank_.begin(), ellipse_rank_.begin() + active_ellipses_, e);
  if (it != ellipse_rank_.begin() + active_ellipses_) {
    std::rotate(it, it + 1, ellipse_rank_.begin() + active_ellipses_);
    --active_ellipses_;
  }
}

void LineGrouper::Exhausted(SearchLineId id) {
  --summary_.growable;
  if (search_.owner_type(id) == OwnerType::kEllipse) {
    --ellipse_growing_[search_.owner(id)];
  } else {
    --growing_[search_.owner(id)];
  }
}

void LineGrouper::Grow(SearchLineId id) {
  const DenseLine& line = search_.line(id);
  const int32_t k = search_.drawn(id);
  int32_t xs[2], ys[2];
  const int n_px = line.StepPixels(k, xs, ys);
  // The step's own pixel leaves the image: the search line is clipped here. (When it leaves
  // along its major axis, this step's corner pixel may still be inside; it is not drawn, and
  // Occupies agrees, since drawn stays k.)
  const int32_t x = xs[n_px - 1], y = ys[n_px - 1];
  if (x < 0 || y < 0 || x >= width_ || y >= height_) {
    search_.set_limit(id, k);
    Exhausted(id);
    return;
  }
  hits_.clear();
  const auto collect = [&](SearchLineId j) { hits_.push_back(j); };
  for (int q = 0; q < n_px; ++q) {
    index_.Draw(search_, id, xs[q], ys[q], collect);
    ++summary_.steps;
  }
  peak_hits_ = std::max(peak_hits_, hits_.size());
  search_.set_drawn(id, k + 1);
  if (!search_.CanGrow(id)) Exhausted(id);
  // All hits of this step, each partner once, in id order (duplicates within one step are
  // skipped, reference 3.2).
  std::sort(hits_.begin(), hits_.end());
  hits_.erase(std::unique(hits_.begin(), hits_.end()), hits_.end());
  summary_.intersections += static_cast<int64_t>(hits_.size());
  for (const SearchLineId j : hits_) Classify(id, j);
}

const LineGroupingSummary& LineGrouper::Run(const Budget& budget,
                                            const JunctionObserver& observer) {
  observer_ = observer ? &observer : nullptr;
  const auto start = std::chrono::steady_clock::now();
  const int64_t first = summary_.cycles;
  // The clock is read every kClockStride cycles: a cycle takes well under a microsecond, so
  // the overshoot stays far below a millisecond while the clock costs nothing measurable.
  constexpr int64_t kClockStride = 64;
  for (;;) {
    if (budget.cycles >= 0 && summary_.cycles - first >= budget.cycles) {
      summary_.stop = StopReason::kCycles;
      break;
    }
    if (summary_.growable == 0 || (active_ == 0 && active_ellipses_ == 0)) {
      summary_.stop = StopReason::kExhausted;
      break;
    }
    if (budget.ms >= 0 && (summary_.cycles - first) % kClockStride == 0) {
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      if (ms >= budget.ms) {
        summary_.stop = StopReason::kTime;
        break;
      }
    }
    Cycle();
    ++summary_.cycles;
  }
  summary_.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  summary_.collinearities = coll_.Size();
  summary_.l_junctions = ljct_.Size();
  summary_.t_junctions = tjct_.Size();
  summary_.e_junctions = ejct_.Size();
  summary_.apexes = apex_.Size();
  summary_.lines = lines_.Size();
  observer_ = nullptr;
  return summary_;
}

// --- junctions (reference 4.1-4.4) ---

void LineGrouper::Inform(JunctionType t, uint32_t id) {
  if (observer_ != nullptr) (*observer_)(JunctionEvent{t, id});
}

double LineGrouper::Accidentalness(double x) const {
  return std::clamp(1.0 - std::exp(-x), 1e-300, 1.0);
}

void LineGrouper::Classify(SearchLineId growing, SearchLineId hit) {
  const SearchKind vi = search_.kind(growing), vj = search_.kind(hit);
  if (search_.owner_type(growing) == OwnerType::kEllipse) {
    CreateE(growing, hit);
    return;
  }
  if (search_.owner_type(hit) == OwnerType::kEllipse) {
    CreateE(hit, growing);
    return;
  }
  const uint32_t oi = search_.owner(growing), oj = search_.owner(hit);
  if (vj == SearchKind::kEdge) {
    if (IsTangent(vi)) CreateT(oi, EndOf(vi), oj);
    return;
  }
  if (vi == SearchKind::kEdge) return;  // an edge never grows
  const int ei = EndOf(vi), ej = EndOf(vj);
  const uint32_t i = PieceAt(oi, ei), j = PieceAt(oj, ej);
  OrdinaryJunction(i, ei, j, ej);
}

void LineGrouper::OrdinaryJunction(uint32_t i, int ei, uint32_t j, int ej, double j_behind_px) {
  const Vec a = Dir(i), b = Dir(j);
  const double angle = std::acos(std::min(1.0, std::abs(a.x * b.x + a.y * b.y)));
  if (angle < options_.collinear_angle) {
    const Vec ti = Tangent(i, ei), tj = Tangent(j, ej);
    if (ti.x * tj.x + ti.y * tj.y > 0) {
      // Both tangents point the same way: the lines converge, to a tip (see the header).
      if (angle >= options_.min_apex_angle) CreateApex(i, ei, j, ej);
    } else {
      CreateCollinearity(i, ei, j, ej, true);
    }
  } else {
    CreateL(i, ei, j, ej, true, j_behind_px);
  }
}

bool LineGrouper::CreateCollinearity(uint32_t i, int ei, uint32_t j, int ej, bool inform) {
  const Vec ti = Tangent(i, ei), tj = Tangent(j, ej);
  // 4.3: the end tangents must point at each other, and no junction yet between the two.
  if (ti.x * tj.x + ti.y * tj.y >= 0) return false;
  if (links_.Linked(i, ei, j) || links_.Linked(j, ej, i)) return false;
  // Line 0 is the longer one.
  if (lines_.length(LineId(j)) > lines_.length(LineId(i))) {
    std::swap(i, j);
    std::swap(ei, ej);
  }
  const Vec p0 = Point(i, ei), p1 = Point(j, ej);
  const double gx = p1.x - p0.x, gy = p1.y - p0.y;
  const double dist = Hypot(gx, gy);
  const double gap = std::max(1.0, dist);
  double gap_cor = gap;
  if (links_.has_t(i, ei) && links_.has_t(j, ej)) {
    // Both near ends are T poles: an occluder bridges the gap; only the rest counts.
    double tx[2] = {0, 0}, ty[2] = {0, 0};
    int found = 0;
    for (uint32_t t = 0; t < tjct_.Size() && found < 2; ++t) {
      const TJunctionId id(t);
      const uint32_t pole = tjct_.line(id, 0).value;
      const int pe = tjct_.end(id, 0);
      if ((pole == i && pe == ei) || (pole == j && pe == ej)) {
        tx[found] = tjct_.x(id);
        ty[found] = tjct_.y(id);
        ++found;
      }
    }
    if (found == 2) gap_cor = std::max(1.0, gap - Hypot(tx[1] - tx[0], ty[1] - ty[0]));
  }
  const Vec a = Tangent(i, ei), b = Tangent(j, ej);
  const double len0 = std::max(1.0, static_cast<double>(lines_.length(LineId(i))));
  const double len1 = std::max(1.0, static_cast<double>(lines_.length(LineId(j))));
  const auto angle = [](Vec u, Vec v) {
    return std::acos(std::clamp(u.x * v.x + u.y * v.y, -1.0, 1.0));
  };
  double alpha, beta;
  if (dist > 1) {
    const Vec g{gx / dist, gy / dist}, mg{-gx / dist, -gy / dist};
    alpha = std::max(std::atan(1.0 / len0), angle(a, g));
    beta = std::max(std::atan(1.0 / len1), angle(b, mg));
  } else {
    alpha = std::max(std::atan(1.0 / len0), angle(a, Vec{-b.x, -b.y}));
    beta = std::max(std::atan(1.0 / len1), angle(b, Vec{-a.x, -a.y}));
  }
  alpha = std::max(alpha, kMinAngle);
  beta = std::max(beta, kMinAngle);
  const double n = 2.0 * lines_.Size();
  const double f_prox = alpha * gap_cor * gap_cor / area_;
  const double f_ori = beta / kPi;
  // f_col: the closer of the two pairs of corresponding sides (4.4); lines running the same
  // way have their LEFT sides on one side.
  const Vec di = Dir(i), dj = Dir(j);
  const std::size_t same = di.x * dj.x + di.y * dj.y >= 0 ? 0 : 1;
  const double f_col =
      std::min(GreyFactor(SideGrey(i, 0), SideGrey(j, static_cast<int>(same))),
               GreyFactor(SideGrey(i, 1), SideGrey(j, 1 - static_cast<int>(same))));
  const double acc = Accidentalness(n * f_prox * f_ori * f_col);
  const double sig = std::max(-std::log(acc), kMinSig);
  const uint32_t ls[2] = {i, j};
  const uint8_t es[2] = {static_cast<uint8_t>(ei), static_cast<uint8_t>(ej)};
  const CollinearityId id = coll_.Append(
      ls, es, static_cast<float>((p0.x + p1.x) / 2), static_cast<float>((p0.y + p1.y) / 2),
      static_cast<float>(gap), static_cast<float>(acc), static_cast<float>(sig));
  links_.Add(i, ei, {JunctionType::kCollinearity, 0, static_cast<uint8_t>(ej), id.value, j, 0});
  links_.Add(j, ej, {JunctionType::kCollinearity, 0, static_cast<uint8_t>(ei), id.value, i, 0});
  if (inform) Inform(JunctionType::kCollinearity, id.value);
  return true;
}

void LineGrouper::CreateE(SearchLineId ellipse_line, SearchLineId line) {
  const uint32_t e = search_.owner(ellipse_line);
  const uint32_t orig = search_.owner(line);
  if (ejct_.Has(orig, e)) return;  // at most one per (line, ellipse), reference 4.5
  const SearchKind k = search_.kind(ellipse_line);
  const int vertex =
      k == SearchKind::kEllipseOuterLeft || k == SearchKind::kEllipseInnerLeft ? 0 : 1;
  const Ellipse& el = ellipses_[e];
  const Vec u{std::cos(el.angle), std::sin(el.angle)};
  const double sign = vertex == 0 ? -1.0 : 1.0;
  const Vec v{el.cx + sign * el.a * u.x, el.cy + sign * el.a * u.y};
  int end;
  if (search_.kind(line) == SearchKind::kEdge) {
    // The line itself: its end nearer to the vertex (reference 4.5).
    const Vec p0 = Point(PieceAt(orig, 0), 0), p1 = Point(PieceAt(orig, 1), 1);
    end = Hypot(p0.x - v.x, p0.y - v.y) <= Hypot(p1.x - v.x, p1.y - v.y) ? 0 : 1;
  } else {
    end = EndOf(search_.kind(line));
  }
  const uint32_t piece = PieceAt(orig, end);
  const Vec p = Point(piece, end), t = Tangent(piece, end);
  // The end tangent meets the major axis: p + s t = v + g u.
  const double denom = Cross(t.x, t.y, u.x, u.y);
  if (std::abs(denom) < std::sin(options_.min_ejunction_angle) || std::abs(denom) < 1e-9) return;
  const double rx = v.x - p.x, ry = v.y - p.y;
  const double s = Cross(rx, ry, u.x, u.y) / denom;
  const double g = Cross(rx, ry, t.x, t.y) / denom;
  if (s > options_.max_ejunction_gap * el.a || s < -options_.max_ejunction_behind * el.a) return;
  // The far end lies outside the ellipse: the line leaves it.
  const Vec f = Point(PieceAt(orig, 1 - end), 1 - end);
  const double fx = f.x - el.cx, fy = f.y - el.cy;
  const double fu = (fx * u.x + fy * u.y) / el.a, fv = (-fx * u.y + fy * u.x) / el.b;
  if (fu * fu + fv * fv <= 1.0) return;
  const EJunctionId id = ejct_.Append(
      orig, end, e, vertex, static_cast<float>(p.x + s * t.x), static_cast<float>(p.y + s * t.y),
      static_cast<float>(std::abs(s)), static_cast<float>(std::abs(g)));
  Inform(JunctionType::kE, id.value);
}

void LineGrouper::CreateApex(uint32_t i, int ei, uint32_t j, int ej) {
  const uint32_t oi = original_[i], oj = original_[j];
  for (uint32_t a = apex_head_[oi]; a != kNone; a = apex_next_[a]) {
    const ApexId id(a / 2);
    const uint32_t other = original_[apex_.line(id, 1 - static_cast<int>(a % 2)).value];
    if (other == oj) return;  // one apex per pair of lines
  }
  const Vec ti = Tangent(i, ei), tj = Tangent(j, ej);
  const double denom = Cross(ti.x, ti.y, tj.x, tj.y);
  if (std::abs(denom) < 1e-9) return;
  const Vec pi = Point(i, ei), pj = Point(j, ej);
  const double rx = pj.x - pi.x, ry = pj.y - pi.y;
  const double si = Cross(rx, ry, tj.x, tj.y) / denom;
  const double sj = Cross(rx, ry, ti.x, ti.y) / denom;
  if (si < -options_.max_behind_px || sj < -options_.max_behind_px) return;
  const double shorter = std::min(lines_.length(LineId(i)), lines_.length(LineId(j)));
  const double gap = std::max(si, sj);
  if (gap > std::max(options_.min_apex_gap_px, options_.max_apex_gap * shorter)) return;
  const double r = std::max(1.0, gap);
  const double acc = Accidentalness(2.0 * lines_.Size() * kPi * r * r / area_);
  const double sig = std::max(-std::log(acc), kMinSig);
  const uint32_t ls[2] = {i, j};
  const uint8_t es[2] = {static_cast<uint8_t>(ei), static_cast<uint8_t>(ej)};
  const ApexId id = apex_.Append(ls, es, static_cast<float>(pi.x + si * ti.x),
                                 static_cast<float>(pi.y + si * ti.y), static_cast<float>(gap),
                                 static_cast<float>(acc), static_cast<float>(sig));
  apex_next_.push_back(apex_head_[oi]);
  apex_head_[oi] = 2 * id.value;
  apex_next_.push_back(apex_head_[oj]);
  apex_head_[oj] = 2 * id.value + 1;
  Inform(JunctionType::kApex, id.value);
}

bool LineGrouper::CreateL(uint32_t i, int ei, uint32_t j, int ej, bool inform, double j_behind_px) {
  const Vec ti = Tangent(i, ei), tj = Tangent(j, ej);
  const double denom = Cross(ti.x, ti.y, tj.x, tj.y);
  // 4.3: tangents must not be parallel; no junction yet between the two at this end.
  if (std::abs(denom) < 1e-9) return false;
  if (links_.Linked(i, ei, j) || links_.Linked(j, ej, i)) return false;
  // Corner: p_i + s_i t_i = p_j + s_j t_j.
  const Vec pi = Point(i, ei), pj = Point(j, ej);
  const double rx = pj.x - pi.x, ry = pj.y - pi.y;
  const double si = Cross(rx, ry, tj.x, tj.y) / denom;
  const double sj = Cross(rx, ry, ti.x, ti.y) / denom;
  // Quirk 2: the corner must lie in front of both ends (up to max_behind_px).
  const double behind_j = j_behind_px >= 0 ? j_behind_px : options_.max_behind_px;
  if (si < -options_.max_behind_px || sj < -behind_j) return false;
  const double cx = pi.x + si * ti.x, cy = pi.y + si * ti.y;
  // Arms: line i is the RIGHT arm if cross(bisector, -t_i) < 0 (4.4).
  double bx = -ti.x - tj.x, by = -ti.y - tj.y;
  const double bl = Hypot(bx, by);
  if (bl > 1e-12) {
    bx /= bl;
    by /= bl;
  }
  const bool i_right = Cross(bx, by, -ti.x, -ti.y) < 0;
  const uint32_t left = i_right ? j : i, right = i_right ? i : j;
  const int left_end = i_right ? ej : ei, right_end = i_right ? ei : ej;
  const double r = std::max(1.0, Hypot(rx, ry));
  const double n = 2.0 * lines_.Size();
  // f_col: the arms' inner sides (4.4), the sides facing the other arm.
  const double f_col =
      GreyFactor(SideGrey(i, SideTowards(i, ei, j, ej)), SideGrey(j, SideTowards(j, ej, i, ei)));
  const double acc = Accidentalness(n * kPi * r * r / area_ * f_col);
  const double sig = std::max(-std::log(acc), kMinSig);
  const uint32_t ls[2] = {left, right};
  const uint8_t es[2] = {static_cast<uint8_t>(left_end), static_cast<uint8_t>(right_end)};
  const LJunctionId id =
      ljct_.Append(ls, es, static_cast<float>(cx), static_cast<float>(cy), static_cast<float>(r),
                   static_cast<float>(acc), static_cast<float>(sig));
  links_.Add(left, left_end,
             {JunctionType::kL, 0, static_cast<uint8_t>(right_end), id.value, right, 0});
  links_.Add(right, right_end,
             {JunctionType::kL, 1, static_cast<uint8_t>(left_end), id.value, left, 0});
  if (inform) Inform(JunctionType::kL, id.value);
  return true;
}

void LineGrouper::CreateT(uint32_t pole_original, int pole_end, uint32_t bar_original) {
  const uint32_t pole = PieceAt(pole_original, pole_end);
  const Vec p = Point(pole, pole_end), t = Tangent(pole, pole_end);
  // The bar piece whose extent contains the projection of the pole's end (4.1 CreateT step 1).
  uint32_t bar = kNone;
  for (uint32_t c = bar_original; c != kNone; c = next_piece_[c]) {
    const Vec s = Point(c, 0), d = Dir(c);
    const double proj = d.x * (p.x - s.x) + d.y * (p.y - s.y);
    if (proj >= 0 && proj <= lines_.length(LineId(c))) {
      bar = c;
      break;
    }
  }
  if (bar == kNone) return;
  // Pole tangent meets the bar line: p + g t = s + b d.
  const Vec s = Point(bar, 0), d = Dir(bar);
  const double denom = Cross(t.x, t.y, d.x, d.y);
  if (std::abs(denom) < 1e-9) return;
  const double rx = s.x - p.x, ry = s.y - p.y;
  const double g = Cross(rx, ry, d.x, d.y) / denom;
  const double b = Cross(rx, ry, t.x, t.y) / denom;
  const double len = lines_.length(LineId(bar));
  if (std::min(b, len - b) >= options_.min_bar_px && !links_.has_t(pole, pole_end)) {
    // Split the bar at its edgel nearest to the intersection (4.1 CreateT step 3).
    const double ix = s.x + b * d.x, iy = s.y + b * d.y;
    const LineId bar_id(bar);
    const auto xs = segments_->x();
    const auto ys = segments_->y();
    uint32_t best = lines_.first_edgel(bar_id);
    double best_d2 = 1e300;
    for (uint32_t e = lines_.first_edgel(bar_id); e <= lines_.last_edgel(bar_id); ++e) {
      const double d2 = (xs[e] - ix) * (xs[e] - ix) + (ys[e] - iy) * (ys[e] - iy);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = e;
      }
    }
    // Both pieces need 2 edgels for a direction.
    if (best > lines_.first_edgel(bar_id) && best < lines_.last_edgel(bar_id)) {
      const uint32_t piece = Split(bar, best);
      if (!CreateCollinearity(bar, 1, piece, 0, false)) CreateL(bar, 1, piece, 0, false);
      // The left bar is the piece whose far end lies left of the pole's tangent.
      const Vec bs = Point(bar, 0);
      const bool bar_left = Cross(t.x, t.y, bs.x - p.x, bs.y - p.y) > 0;
      const uint32_t left = bar_left ? bar : piece, right = bar_left ? piece : bar;
      const int left_end = bar_left ? 1 : 0, right_end = bar_left ? 0 : 1;
      CreateL(pole, pole_end, left, left_end, true);
      CreateL(right, right_end, pole, pole_end, true);
      const double gap = std::max(1.0, std::abs(g));
      const double acc = Accidentalness(p_e_ * kPi * gap * gap / 2);
      const double sig = std::max(-std::log(acc), kMinSig);
      const uint32_t ls[3] = {pole, left, right};
      const uint8_t es[3] = {static_cast<uint8_t>(pole_end), static_cast<uint8_t>(left_end),
                             static_cast<uint8_t>(right_end)};
      const TJunctionId id =
          tjct_.Append(ls, es, static_cast<float>(ix), static_cast<float>(iy),
                       static_cast<float>(gap), static_cast<float>(acc), static_cast<float>(sig));
      links_.set_t(pole, pole_end);
      links_.Add(pole, pole_end,
                 {JunctionType::kT, 0, static_cast<uint8_t>(left_end), id.value, left, 0});
      // The bars' ends at the split get the T too, so that a later split of a bar moves the
      // T's bar slot to the new piece (Split relinks through the END links). The growth
      // policy's counters and has_t ignore these passive links.
      links_.Add(left, left_end,
                 {JunctionType::kT, 0, static_cast<uint8_t>(pole_end), id.value, pole, 0});
      links_.Add(right, right_end,
                 {JunctionType::kT, 0, static_cast<uint8_t>(pole_end), id.value, pole, 0});
      Inform(JunctionType::kT, id.value);
      return;
    }
  }
  // The bar would be too short: an ordinary junction at the bar's nearer end (4.1 step 4).
  // Decision: the bar runs on past the corner by up to min_bar_px, so the corner may lie
  // that far behind the bar's end (quirk 2's max_behind_px would refuse a corner that a
  // slightly overshooting edge, such as a box side fitted a few px past its top's fold,
  // makes; the pole's end keeps max_behind_px).
  const int bar_end = b < len / 2 ? 0 : 1;
  OrdinaryJunction(pole, pole_end, bar, bar_end,
                   std::max(options_.max_behind_px, options_.min_bar_px + kBarBehindSlackPx));
}

uint32_t LineGrouper::Split(uint32_t piece, uint32_t edgel) {
  const LineId old_id(piece);
  const LineId new_id = lines_.Append(lines_.segment(old_id), edgel, lines_.last_edgel(old_id));
  const uint32_t fresh = new_id.value;
  original_.push_back(original_[piece]);
  next_piece_.push_back(next_piece_[piece]);
  next_piece_[piece] = fresh;
  lines_.SetLastEdgel(old_id, edgel);
  Refit(piece);
  Refit(fresh);
  lines_.set_significance(new_id, lines_.significance(old_id));
  // END junctions move to the new piece (4.2): the links, the junction records, and the
  // partners' back links.
  links_.GrowTo(lines_.Size());
  links_.MoveEnd(piece, fresh, 1);
  for (uint32_t l = links_.head(fresh, 1); l != LineEndLinks::kNone; l = links_.link(l).next) {
    const auto link = links_.link(l);
    const auto relink = [&](auto& store, auto id, int slots) {
      for (int k = 0; k < slots; ++k) {
        if (store.line(id, k).value == piece && store.end(id, k) == 1)
          store.set_line(id, k, new_id);
      }
    };
    switch (link.type) {
      case JunctionType::kCollinearity:
        relink(coll_, CollinearityId(link.junction), 2);
        break;
      case JunctionType::kL:
        relink(ljct_, LJunctionId(link.junction), 2);
        break;
      case JunctionType::kT:
        relink(tjct_, TJunctionId(link.junction), 3);
        break;
      case JunctionType::kE:
      case JunctionType::kApex:
        break;  // not in the line-end links
    }
    for (uint32_t q = links_.head(link.partner, link.partner_end); q != LineEndLinks::kNone;
         q = links_.link(q).next) {
      auto& back = links_.mutable_link(q);
      if (back.partner == piece && back.partner_end == 1 && back.junction == link.junction &&
          back.type == link.type) {
        back.partner = fresh;
      }
    }
  }
  ++summary_.splits;
  return fresh;
}

void LineGrouper::Refit(uint32_t line) {
  const LineId id(line);
  const uint32_t first = lines_.first_edgel(id);
  const uint32_t n = lines_.edgel_count(id);
  const FittedLine f =
      FitLineTls(segments_->x().subspan(first, n), segments_->y().subspan(first, n));
  lines_.SetGeometry(id, f.x1, f.y1, f.x2, f.y2);
  // New geometry, new sides (measured when next asked for).
  if (side_grey_.size() < 2 * (static_cast<std::size_t>(line) + 1)) {
    side_grey_.resize(2 * (static_cast<std::size_t>(line) + 1), kUnmeasured);
  }
  side_grey_[2 * static_cast<std::size_t>(line)] = kUnmeasured;
  side_grey_[2 * static_cast<std::size_t>(line) + 1] = kUnmeasured;
}

float LineGrouper::SideGrey(uint32_t line, int side) {
  const std::size_t k = 2 * static_cast<std::size_t>(line);
  if (side_grey_[k] == kUnmeasured) MeasureSides(line);
  return side_grey_[k + static_cast<std::size_t>(side)];
}

void LineGrouper::MeasureSides(uint32_t line) {
  float* out = side_grey_.data() + 2 * static_cast<std::size_t>(line);
  out[0] = out[1] = -1.0f;
  if (!options_.grey_factor || image_.gray == nullptr || image_.state == nullptr) return;
  const Vec p0 = Point(line, 0), d = Dir(line);
  const double len = lines_.length(LineId(line));
  // The nearest pixel, rounding halves up (RoundToPixel: no libm call).
  const auto pixel = [&](double x, double y, long& px, long& py) {
    px = RoundToPixel(x);
    py = RoundToPixel(y);
    return px >= 0 && py >= 0 && px < image_.width && py < image_.height;
  };
  for (int side = 0; side < 2; ++side) {
    // LEFT is (-dy, dx), the reference's NormalAntiClockwise (4.4).
    const double nx = side == 0 ? -d.y : d.y, ny = side == 0 ? d.x : -d.x;
    double sum = 0;
    int count = 0;
    for (int k = 0; k < kSideSamples; ++k) {
      const double t = len * (0.25 + 0.5 * (k + 0.5) / kSideSamples);
      const double sx = p0.x + t * d.x, sy = p0.y + t * d.y;
      int stop = kSideReachPx;
      for (int o = kSideStartPx; o <= kSideReachPx; ++o) {
        long px, py;
        if (!pixel(sx + o * nx, sy + o * ny, px, py)) {
          stop = o - 1;
          break;
        }
        if (image_.state[static_cast<std::size_t>(py) * static_cast<std::size_t>(image_.width) +
                         static_cast<std::size_t>(px)] == kEdgePixelState) {
          stop = o;
          break;
        }
      }
      if (stop < kSideStartPx) continue;
      const double mid = 0.5 * (kSideStartPx + stop);
      long px, py;
      if (!pixel(sx + mid * nx, sy + mid * ny, px, py)) continue;
      sum += image_.gray[static_cast<std::size_t>(py) * static_cast<std::size_t>(image_.width) +
                         static_cast<std::size_t>(px)];
      ++count;
    }
    if (count > 0) out[side] = static_cast<float>(sum / count);
  }
}

double LineGrouper::GreyFactor(float a, float b) const {
  if (a < 0 || b < 0) return 1.0;
  const double col = std::max(1.0, std::abs(static_cast<double>(a) - b));
  return std::max(options_.min_grey_factor, std::min(1.0, 2.0 * col / kGreyLevels));
}

int LineGrouper::SideTowards(uint32_t i, int ei, uint32_t j, int ej) const {
  const Vec p = Point(i, ei), d = Dir(i), q = Point(j, 1 - ej);
  // cross(d, q - p) > 0: q lies along (-dy, dx), the LEFT side.
  return Cross(d.x, d.y, q.x - p.x, q.y - p.y) > 0 ? 0 : 1;
}

}  // namespace gestalt
