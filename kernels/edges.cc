#include "kernels/edges.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace gestalt {
namespace {

// Per-pixel linking states. Non-maximum suppression writes kNone / kMaximum; linking first
// sorts the maxima by the hysteresis thresholds into kWeak / kStrong, then marks progress.
// A pixel is available to a chain while (state & kAvailableMask) != 0.
enum EdgelState : uint8_t {
  kNone = 0,     // not a maximum, or a maximum below the low threshold
  kMaximum = 1,  // suppressed maximum (before linking)
  kWeak = 1,     // maximum in [low, high): joins chains, never seeds one
  kQueued = 2,   // maximum next to a chain, waiting to start a chain of its own
  kStrong = 3,   // maximum >= high: seeds a chain
  kVisited = 4,  // taken by a chain
};
constexpr uint8_t kAvailableMask = 3;
static_assert(kVisited == kEdgePixelState);

// tan(22.5 deg) x 1024: splits gradient directions into horizontal, vertical and diagonal
// sectors for non-maximum suppression (the classical Canny sectors).
constexpr int32_t kTan22_5Q10 = 424;

// The neighbour along the (quantised) gradient direction, as (dx, dy).
struct Offset {
  int dx;
  int dy;
};

// Branch-free (selects): the sector of an edgel's gradient is unpredictable along a chain.
// Must agree with the sector choice in SuppressRow.
inline Offset GradientSector(int32_t gx, int32_t gy) {
  const int32_t ax = std::abs(gx);
  const int32_t ay = std::abs(gy);
  const bool horizontal = ay * 1024 <= ax * kTan22_5Q10;
  const bool vertical = ax * 1024 <= ay * kTan22_5Q10;
  const int diagonal_dx = (gx ^ gy) >= 0 ? 1 : -1;
  return {horizontal ? 1 : (vertical ? 0 : diagonal_dx), horizontal ? 0 : 1};
}

// The row loops below are written branch-free so that the compiler vectorises them; each is a
// function of its own so that restrict qualifiers spare alias checks, and is compiled twice
// (AVX2 and the baseline ISA, picked at load time) since the build targets baseline x86-64.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define GESTALT_ROW_KERNEL __attribute__((target_clones("avx2", "default")))
#else
#define GESTALT_ROW_KERNEL
#endif

// Vertical 5-tap passes of one row: smoothing into vs, derivative into vd.
GESTALT_ROW_KERNEL void VerticalPass(const uint8_t* __restrict r0, const uint8_t* __restrict r1,
                                     const uint8_t* __restrict r2, const uint8_t* __restrict r3,
                                     const uint8_t* __restrict r4, int16_t* __restrict vs,
                                     int16_t* __restrict vd, int w) {
  for (int x = 0; x < w; ++x) {
    const int a = r0[x], b = r1[x], c = r2[x], d = r3[x], e = r4[x];
    vs[x] = static_cast<int16_t>(a + 4 * b + 6 * c + 4 * d + e);
    vd[x] = static_cast<int16_t>(-a - 2 * b + 2 * d + e);
  }
}

// Horizontal passes: gx = derivative of vs, gy = smoothing of vd, and the magnitude.
GESTALT_ROW_KERNEL void HorizontalPass(const int16_t* __restrict vs, const int16_t* __restrict vd,
                                       int16_t* __restrict out_x, int16_t* __restrict out_y,
                                       uint16_t* __restrict out_m, int w) {
  for (int x = kGradientBorder; x < w - kGradientBorder; ++x) {
    const int gx = -vs[x - 2] - 2 * vs[x - 1] + 2 * vs[x + 1] + vs[x + 2];
    const int gy = vd[x - 2] + 4 * vd[x - 1] + 6 * vd[x] + 4 * vd[x + 1] + vd[x + 2];
    out_x[x] = static_cast<int16_t>(gx);
    out_y[x] = static_cast<int16_t>(gy);
    out_m[x] = static_cast<uint16_t>(std::sqrt(static_cast<float>(gx * gx + gy * gy)) + 0.5f);
  }
}

// Per pixel, the chroma gradient (tx, ty, tm) where its magnitude times weight_q10 / 1024
// exceeds the one in out (ComputeColourGradientRows).
GESTALT_ROW_KERNEL void KeepStronger(const int16_t* __restrict tx, const int16_t* __restrict ty,
                                     const uint16_t* __restrict tm, uint32_t weight_q10,
                                     int16_t* __restrict out_x, int16_t* __restrict out_y,
                                     uint16_t* __restrict out_m, int w) {
  for (int x = kGradientBorder; x < w - kGradientBorder; ++x) {
    const uint16_t m = static_cast<uint16_t>((tm[x] * weight_q10 + 512) >> 10);
    const bool take = m > out_m[x];
    out_x[x] = take ? tx[x] : out_x[x];
    out_y[x] = take ? ty[x] : out_y[x];
    out_m[x] = take ? m : out_m[x];
  }
}

// Non-maximum suppression of one row (m points at the row; the rows above and below are
// read too). Row sums fit in 32 bits (width <= 32768, |g| < 2^16).
GESTALT_ROW_KERNEL void SuppressRow(const uint16_t* __restrict m, const int16_t* __restrict gxr,
                                    const int16_t* __restrict gyr, int w, int32_t floor_mag,
                                    uint8_t* __restrict st, uint32_t& sum, uint32_t& count) {
  const uint16_t* up = m - w;
  const uint16_t* dn = m + w;
  uint32_t row_sum = 0;
  uint32_t row_count = 0;
  for (int x = kGradientBorder; x < w - kGradientBorder; ++x) {
    const int32_t gx = gxr[x];
    const int32_t gy = gyr[x];
    const int32_t m0 = m[x];
    const int32_t ax = std::abs(gx);
    const int32_t ay = std::abs(gy);
    // Every neighbour is loaded unconditionally; selects pick the pair of the sector.
    const int32_t ml = m[x - 1], mr = m[x + 1];
    const int32_t ul = up[x - 1], uc = up[x], ur = up[x + 1];
    const int32_t dl = dn[x - 1], dc = dn[x], dr = dn[x + 1];
    const bool horizontal = ay * 1024 <= ax * kTan22_5Q10;
    const bool vertical = ax * 1024 <= ay * kTan22_5Q10;
    const bool same_sign = (gx ^ gy) >= 0;
    const int32_t ad = same_sign ? ul : ur;
    const int32_t bd = same_sign ? dr : dl;
    const int32_t a = horizontal ? ml : (vertical ? uc : ad);
    const int32_t b = horizontal ? mr : (vertical ? dc : bd);
    // Strict on one side, non-strict on the other: a plateau of two equal pixels (an ideal
    // step between pixel centres) keeps exactly one of them.
    const bool is_max = (m0 >= floor_mag) & (m0 > a) & (m0 >= b);
    st[x] = static_cast<uint8_t>(is_max);
    row_sum += is_max ? static_cast<uint32_t>(m0) : 0u;
    row_count += is_max ? 1u : 0u;
  }
  sum = row_sum;
  count = row_count;
}

}  // namespace

void EdgeScratch::Reserve(int w, int h) {
  GESTALT_CHECK(w >= 0 && h >= 0);
  width = w;
  height = h;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  gx.resize(n);
  gy.resize(n);
  mag.resize(n);
  state.resize(n);
  stack.resize(n);
  walk.reserve(n);
}

void EdgeScratch::ReserveColour() {
  gray_gx.resize(gx.size());
  gray_gy.resize(gy.size());
}

void EdgelChains::Clear() {
  x.clear();
  y.clear();
  chain_end.clear();
}

void EdgelChains::Reserve(std::size_t edgels, std::size_t chains) {
  x.reserve(edgels);
  y.reserve(edgels);
  chain_end.reserve(chains);
}

namespace {
// Zeroes the whole gradient row y if it lies within kGradientBorder of the top or bottom (or
// the image is too narrow for the operator) and returns true; else zeroes only its border
// columns, which the horizontal pass does not write.
bool ZeroBorder(int y, int w, int h, int16_t* out_x, int16_t* out_y, uint16_t* out_m) {
  if (y < kGradientBorder || y >= h - kGradientBorder || w < 2 * kGradientBorder + 1) {
    std::fill_n(out_x, w, int16_t{0});
    std::fill_n(out_y, w, int16_t{0});
    std::fill_n(out_m, w, uint16_t{0});
    return true;
  }
  for (int x = 0; x < kGradientBorder; ++x) {
    out_x[x] = out_y[x] = 0;
    out_m[x] = 0;
    out_x[w - 1 - x] = out_y[w - 1 - x] = 0;
    out_m[w - 1 - x] = 0;
  }
  return false;
}
}  // namespace

// Smoothing and derivative are separable: [1 4 6 4 1] (binomial, sigma = 1) across, and
// [-1 -2 0 2 1] ([1 2 1] smoothing convolved with a central difference) along the derivative.
// This is the 3x3 Sobel operator applied after [1 2 1]^2 pre-smoothing, i.e. a sigma ~ 1
// Gaussian derivative: enough to suppress JPEG and sensor noise while keeping 1-px accuracy.
// It replaces the reference's recursive Deriche filter (alpha = 0.6), which has a similar
// width but needs float IIR passes over the whole image.
void ComputeGradientRows(ImageView<const uint8_t> gray, RowRange rows, EdgeScratch& scratch,
                         std::span<int16_t> row_tmp) {
  const int w = gray.width;
  const int h = gray.height;
  GESTALT_CHECK(scratch.width == w && scratch.height == h);
  GESTALT_CHECK(row_tmp.size() >= 2 * static_cast<std::size_t>(w));
  int16_t* __restrict vs = row_tmp.data();
  int16_t* __restrict vd = row_tmp.data() + w;
  for (int y = rows.begin; y < rows.end; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    int16_t* out_x = scratch.gx.data() + base;
    int16_t* out_y = scratch.gy.data() + base;
    uint16_t* out_m = scratch.mag.data() + base;
    if (ZeroBorder(y, w, h, out_x, out_y, out_m)) continue;
    VerticalPass(gray.Row(y - 2), gray.Row(y - 1), gray.Row(y), gray.Row(y + 1), gray.Row(y + 2),
                 vs, vd, w);
    HorizontalPass(vs, vd, out_x, out_y, out_m, w);
  }
}

void ComputeColourGradientRows(ImageView<const uint8_t> gray,
                               std::span<const ImageView<const uint8_t>, 2> chroma,
                               float colour_weight, RowRange rows, EdgeScratch& scratch,
                               std::span<int16_t> row_tmp) {
  const int w = gray.width;
  const int h = gray.height;
  for (const ImageView<const uint8_t>& p : chroma) GESTALT_CHECK(p.width == w && p.height == h);
  GESTALT_CHECK(colour_weight >= 0 && colour_weight <= 1);
  const uint32_t weight_q10 = static_cast<uint32_t>(std::lround(colour_weight * 1024.0f));
  GESTALT_CHECK(scratch.width == w && scratch.height == h);
  GESTALT_CHECK(scratch.gray_gx.size() == scratch.gx.size() &&
                scratch.gray_gy.size() == scratch.gy.size());
  GESTALT_CHECK(row_tmp.size() >= kColourGradientTmpRows * static_cast<std::size_t>(w));
  int16_t* __restrict vs = row_tmp.data();
  int16_t* __restrict vd = vs + w;
  int16_t* __restrict tx = vd + w;
  int16_t* __restrict ty = tx + w;
  // Signed and unsigned variants of one type may alias: the magnitude row reuses int16 room.
  uint16_t* __restrict tm = reinterpret_cast<uint16_t*>(ty + w);
  for (int y = rows.begin; y < rows.end; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    int16_t* out_x = scratch.gx.data() + base;
    int16_t* out_y = scratch.gy.data() + base;
    uint16_t* out_m = scratch.mag.data() + base;
    if (ZeroBorder(y, w, h, out_x, out_y, out_m)) {
      std::fill_n(scratch.gray_gx.data() + base, w, int16_t{0});
      std::fill_n(scratch.gray_gy.data() + base, w, int16_t{0});
      continue;
    }
    VerticalPass(gray.Row(y - 2), gray.Row(y - 1), gray.Row(y), gray.Row(y + 1), gray.Row(y + 2),
                 vs, vd, w);
    HorizontalPass(vs, vd, out_x, out_y, out_m, w);
    std::copy(out_x, out_x + w, scratch.gray_gx.data() + base);
    std::copy(out_y, out_y + w, scratch.gray_gy.data() + base);
    for (const ImageView<const uint8_t>& p : chroma) {
      VerticalPass(p.Row(y - 2), p.Row(y - 1), p.Row(y), p.Row(y + 1), p.Row(y + 2), vs, vd, w);
      HorizontalPass(vs, vd, tx, ty, tm, w);
      KeepStronger(tx, ty, tm, weight_q10, out_x, out_y, out_m, w);
    }
  }
}

MaximaStats SuppressNonMaximaRows(RowRange rows, const EdgeOptions& options, EdgeScratch& scratch) {
  const int w = scratch.width;
  const int h = scratch.height;
  const int32_t floor_mag =
      static_cast<int32_t>(std::max(1.0f, options.min_magnitude_grey * kGradientScale));
  MaximaStats stats;
  for (int y = rows.begin; y < rows.end; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    uint8_t* st = scratch.state.data() + base;
    std::fill(st, st + w, uint8_t{kNone});
    if (y < kGradientBorder || y >= h - kGradientBorder) continue;
    const uint16_t* m = scratch.mag.data() + base;
    const int16_t* gxr = scratch.gx.data() + base;
    const int16_t* gyr = scratch.gy.data() + base;
    uint32_t row_sum = 0;
    uint32_t row_count = 0;
    SuppressRow(m, gxr, gyr, w, floor_mag, st, row_sum, row_count);
    if (y % kNoiseSampleStep == 0) {
      for (int x = kGradientBorder; x < w - kGradientBorder; x += kNoiseSampleStep) {
        ++stats.histogram[std::min(m[x] / kNoiseBinWidth, kNoiseBins - 1)];
      }
    }
    stats.sum += row_sum;
    stats.count += row_count;
  }
  return stats;
}

HysteresisThresholds ComputeThresholds(const MaximaStats& stats, const EdgeOptions& options) {
  const double mean =
      stats.count == 0 ? 0.0 : static_cast<double>(stats.sum) / static_cast<double>(stats.count);
  // Lower quartile of the sampled magnitudes (bin centre) -> noise sigma of one gradient
  // component. The lower quartile, not the median: in a photograph, a quarter of the pixels
  // is usually flat (sky, walls, floor), while texture inflates the median.
  uint64_t samples = 0;
  for (const uint32_t c : stats.histogram) samples += c;
  double noise_sigma = 0.0;
  if (samples > 0) {
    uint64_t below = 0;
    int bin = 0;
    while (bin < kNoiseBins - 1 && 4 * (below + stats.histogram[bin]) < samples) {
      below += stats.histogram[bin++];
    }
    constexpr double kRayleighQuartile = 0.7585276164409185;  // sqrt(-2 ln(3/4))
    noise_sigma = (bin + 0.5) * kNoiseBinWidth / kRayleighQuartile;
  }
  const double high = std::max({static_cast<double>(options.high_factor) * mean,
                                static_cast<double>(options.min_high_grey) * kGradientScale,
                                static_cast<double>(options.noise_sigmas) * noise_sigma});
  const double low = std::max(static_cast<double>(options.low_ratio) * high,
                              static_cast<double>(options.min_magnitude_grey) * kGradientScale);
  HysteresisThresholds t;
  t.high = static_cast<uint16_t>(std::min(65535.0, std::ceil(high)));
  t.low = static_cast<uint16_t>(std::min(static_cast<double>(t.high), std::ceil(low)));
  return t;
}

namespace {

// The 8 neighbours and their unit directions.
constexpr int kNeighbourDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kNeighbourDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr float kInvSqrt2 = 0.70710678f;
constexpr float kNeighbourUx[8] = {1, kInvSqrt2, 0, -kInvSqrt2, -1, -kInvSqrt2, 0, kInvSqrt2};
constexpr float kNeighbourUy[8] = {0, kInvSqrt2, 1, kInvSqrt2, 0, -kInvSqrt2, -1, -kInvSqrt2};

// Sorts the maxima of one row by the thresholds (vectorised; no branches).
void ClassifyRow(const uint16_t* __restrict mag, uint8_t* __restrict state, int n, uint16_t low,
                 uint16_t high) {
  for (int x = 0; x < n; ++x) {
    const uint8_t is_max = state[x] == kMaximum;
    const uint8_t weak = is_max & static_cast<uint8_t>(mag[x] >= low);
    const uint8_t strong = is_max & static_cast<uint8_t>(mag[x] >= high);
    state[x] = static_cast<uint8_t>(weak | (strong << 1));  // kNone, kWeak or kStrong
  }
}

// Bit 7 of each byte of the result is set where the byte of `word` equals `value`.
inline uint64_t BytesEqual(uint64_t word, uint8_t value) {
  constexpr uint64_t kOnes = 0x0101010101010101ull;
  constexpr uint64_t kLows = 0x7F7F7F7F7F7F7F7Full;
  const uint64_t t = word ^ (kOnes * value);  // zero bytes where word == value
  // Exact zero-byte test (no carries between bytes): bit 7 set iff the byte of t is 0.
  return ~(((t & kLows) + kLows) | t | kLows);
}

class Linker {
 public:
  Linker(HysteresisThresholds t, const EdgeOptions& options, EdgeScratch& s, EdgelChains& out)
      : min_chain_(options.min_chain_edgels),
        inv_width_(1.0 / std::max(1, s.width)),
        thresholds_(t),
        s_(s),
        out_(out),
        stack_(s.stack.data()) {
    for (int k = 0; k < 8; ++k) {
      offset_[k] = kNeighbourDy[k] * s.width + kNeighbourDx[k];
    }
  }

  void Run() {
    const std::size_t n = s_.state.size();
    for (std::size_t row = 0; row < n; row += static_cast<std::size_t>(s_.width)) {
      ClassifyRow(s_.mag.data() + row, s_.state.data() + row, s_.width, thresholds_.low,
                  thresholds_.high);
    }
    // Seeds in raster order, found eight states at a time.
    const uint8_t* st = s_.state.data();
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t word;
      std::memcpy(&word, st + i, 8);
      for (uint64_t hits = BytesEqual(word, kStrong); hits != 0; hits &= hits - 1) {
        const std::size_t p = i + static_cast<std::size_t>(std::countr_zero(hits) >> 3);
        // An earlier chain of this word may have taken or queued the pixel meanwhile.
        if (st[p] == kStrong) TraceConnected(static_cast<int32_t>(p));
      }
    }
    for (; i < n; ++i) {
      if (st[i] == kStrong) TraceConnected(static_cast<int32_t>(i));
    }
  }

 private:
  // The chain through `seed`, then (hysteresis) chains from every maximum it touches.
  void TraceConnected(int32_t seed) {
    TraceFrom(seed);
    while (stack_size_ > 0) {
      const int32_t j = stack_[--stack_size_];
      if (s_.state[j] == kQueued) TraceFrom(j);
    }
  }

  // Tangent of the edge at pixel i (perpendicular to the gradient). Not normalised: only the
  // sign and the argmax of dot products with it are used.
  void Tangent(int32_t i, float& tx, float& ty) const {
    tx = -static_cast<float>(s_.gy[i]);
    ty = static_cast<float>(s_.gx[i]);
  }

  // Walks from `start` along (tx, ty), appending the pixels to s_.walk. Every available
  // neighbour of a chain pixel is queued as it is seen (hysteresis: it is connected to a
  // strong edgel); one the walk then takes is no longer "queued" and is skipped later.
  void Walk(int32_t start, float tx, float ty) {
    int32_t cur = start;
    for (;;) {
      int best = -1;
      float best_score = 0.0f;  // a step must go forwards (< 90 degrees from the tangent)
      for (int k = 0; k < 8; ++k) {
        const int32_t q = cur + offset_[k];
        const uint8_t sq = s_.state[q];
        if ((sq & kAvailableMask) == 0) continue;
        if (sq != kQueued) {
          s_.state[q] = kQueued;
          stack_[stack_size_++] = q;
        }
        const float score = kNeighbourUx[k] * tx + kNeighbourUy[k] * ty;
        if (score > best_score) {
          best_score = score;
          best = k;
        }
      }
      if (best < 0) return;
      cur += offset_[best];
      s_.state[cur] = kVisited;
      s_.walk.push_back(cur);
      // Orient the new pixel's tangent like the step just taken.
      float nx, ny;
      Tangent(cur, nx, ny);
      if (nx * kNeighbourUx[best] + ny * kNeighbourUy[best] < 0) {
        nx = -nx;
        ny = -ny;
      }
      tx = nx;
      ty = ny;
    }
  }

  void TraceFrom(int32_t seed) {
    s_.state[seed] = kVisited;
    s_.walk.clear();
    float tx, ty;
    Tangent(seed, tx, ty);
    Walk(seed, -tx, -ty);
    std::reverse(s_.walk.begin(), s_.walk.end());
    s_.walk.push_back(seed);
    Walk(seed, tx, ty);
    if (static_cast<int>(s_.walk.size()) < min_chain_) return;
    for (const int32_t p : s_.walk) EmitEdgel(p);
    out_.chain_end.push_back(static_cast<uint32_t>(out_.x.size()));
  }

  // Sub-pixel position: the vertex of the parabola through |g| at the pixel and its two
  // neighbours along the quantised gradient direction.
  void EmitEdgel(int32_t p) {
    const int w = s_.width;
    const Offset o = GradientSector(s_.gx[p], s_.gy[p]);
    const int32_t step = o.dy * w + o.dx;
    const float ma = s_.mag[p - step];
    const float m0 = s_.mag[p];
    const float mb = s_.mag[p + step];
    const float denom = ma - 2.0f * m0 + mb;
    float delta = denom < 0.0f ? 0.5f * (ma - mb) / denom : 0.0f;
    delta = std::clamp(delta, -0.5f, 0.5f);
    // Row and column without an integer division (exact for images of < 2^31 pixels).
    int32_t y = static_cast<int32_t>(static_cast<double>(p) * inv_width_);
    int32_t x = p - y * w;
    if (x < 0) {
      --y;
      x += w;
    } else if (x >= w) {
      ++y;
      x -= w;
    }
    out_.x.push_back(static_cast<float>(x) + delta * static_cast<float>(o.dx));
    out_.y.push_back(static_cast<float>(y) + delta * static_cast<float>(o.dy));
  }

  int min_chain_;
  double inv_width_;
  HysteresisThresholds thresholds_;
  int32_t offset_[8];
  EdgeScratch& s_;
  EdgelChains& out_;
  // Work list of queued pixels. Each pixel is queued at most once, so width x height entries
  // (EdgeScratch::stack's size) always suffice.
  int32_t* stack_;
  std::size_t stack_size_ = 0;
};

}  // namespace

void LinkEdges(HysteresisThresholds thresholds, const EdgeOptions& options, EdgeScratch& scratch,
               EdgelChains& chains) {
  chains.Clear();
  Linker(thresholds, options, scratch, chains).Run();
}

}  // namespace gestalt
