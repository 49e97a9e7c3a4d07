#include "kernels/edges.h"

#include <algorithm>
#include <cmath>

namespace gestalt {
namespace {

// Per-pixel linking states.
enum EdgelState : uint8_t {
  kNone = 0,     // not a maximum (or below the magnitude floor)
  kMaximum = 1,  // suppressed maximum, not yet linked
  kVisited = 2,  // taken by a chain
  kQueued = 3,   // maximum next to a chain, waiting to start a chain of its own
};

// tan(22.5 deg) x 1024: splits gradient directions into horizontal, vertical and diagonal
// sectors for non-maximum suppression (the classical Canny sectors).
constexpr int32_t kTan22_5Q10 = 424;

// The neighbour along the (quantised) gradient direction, as (dx, dy).
struct Offset {
  int dx;
  int dy;
};

inline Offset GradientSector(int32_t gx, int32_t gy) {
  const int32_t ax = gx < 0 ? -gx : gx;
  const int32_t ay = gy < 0 ? -gy : gy;
  if (ay * 1024 <= ax * kTan22_5Q10) return {1, 0};
  if (ax * 1024 <= ay * kTan22_5Q10) return {0, 1};
  return (gx > 0) == (gy > 0) ? Offset{1, 1} : Offset{-1, 1};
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
  stack.reserve(n);
  walk.reserve(n);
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
  int16_t* vs = row_tmp.data();
  int16_t* vd = row_tmp.data() + w;
  for (int y = rows.begin; y < rows.end; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    int16_t* out_x = scratch.gx.data() + base;
    int16_t* out_y = scratch.gy.data() + base;
    uint16_t* out_m = scratch.mag.data() + base;
    if (y < kGradientBorder || y >= h - kGradientBorder || w < 2 * kGradientBorder + 1) {
      std::fill(out_x, out_x + w, int16_t{0});
      std::fill(out_y, out_y + w, int16_t{0});
      std::fill(out_m, out_m + w, uint16_t{0});
      continue;
    }
    const uint8_t* r0 = gray.Row(y - 2);
    const uint8_t* r1 = gray.Row(y - 1);
    const uint8_t* r2 = gray.Row(y);
    const uint8_t* r3 = gray.Row(y + 1);
    const uint8_t* r4 = gray.Row(y + 2);
    for (int x = 0; x < w; ++x) {
      const int a = r0[x], b = r1[x], c = r2[x], d = r3[x], e = r4[x];
      vs[x] = static_cast<int16_t>(a + 4 * b + 6 * c + 4 * d + e);
      vd[x] = static_cast<int16_t>(-a - 2 * b + 2 * d + e);
    }
    for (int x = 0; x < kGradientBorder; ++x) {
      out_x[x] = out_y[x] = 0;
      out_m[x] = 0;
      out_x[w - 1 - x] = out_y[w - 1 - x] = 0;
      out_m[w - 1 - x] = 0;
    }
    for (int x = kGradientBorder; x < w - kGradientBorder; ++x) {
      const int gx = -vs[x - 2] - 2 * vs[x - 1] + 2 * vs[x + 1] + vs[x + 2];
      const int gy = vd[x - 2] + 4 * vd[x - 1] + 6 * vd[x] + 4 * vd[x + 1] + vd[x + 2];
      out_x[x] = static_cast<int16_t>(gx);
      out_y[x] = static_cast<int16_t>(gy);
      out_m[x] = static_cast<uint16_t>(
          std::sqrt(static_cast<float>(gx * gx + gy * gy)) + 0.5f);
    }
  }
}

MaximaStats SuppressNonMaximaRows(RowRange rows, const EdgeOptions& options,
                                  EdgeScratch& scratch) {
  const int w = scratch.width;
  const int h = scratch.height;
  const auto floor_mag = static_cast<uint16_t>(
      std::max(1.0f, options.min_magnitude_grey * kGradientScale));
  MaximaStats stats;
  for (int y = rows.begin; y < rows.end; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * w;
    uint8_t* st = scratch.state.data() + base;
    std::fill(st, st + w, uint8_t{kNone});
    if (y < kGradientBorder || y >= h - kGradientBorder) continue;
    const uint16_t* m = scratch.mag.data() + base;
    const int16_t* gx = scratch.gx.data() + base;
    const int16_t* gy = scratch.gy.data() + base;
    for (int x = kGradientBorder; x < w - kGradientBorder; ++x) {
      const uint16_t m0 = m[x];
      if (m0 < floor_mag) continue;
      const Offset o = GradientSector(gx[x], gy[x]);
      const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(o.dy) * w + o.dx;
      // Strict on one side, non-strict on the other: a plateau of two equal pixels (an
      // ideal step between pixel centres) keeps exactly one of them.
      if (m0 > m[x - step] && m0 >= m[x + step]) {
        st[x] = kMaximum;
        stats.sum += m0;
        ++stats.count;
      }
    }
  }
  return stats;
}

HysteresisThresholds ComputeThresholds(const MaximaStats& stats, const EdgeOptions& options) {
  const double mean =
      stats.count == 0 ? 0.0 : static_cast<double>(stats.sum) / static_cast<double>(stats.count);
  const double high = std::max(static_cast<double>(options.high_factor) * mean,
                               static_cast<double>(options.min_high_grey) * kGradientScale);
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

// A step may turn by at most ~95 degrees from the local edge tangent: sharper turns belong to
// another edge (a branch), which then starts a chain of its own.
constexpr float kMinStepAlignment = -0.1f;

class Linker {
 public:
  Linker(HysteresisThresholds t, const EdgeOptions& options, EdgeScratch& s, EdgelChains& out)
      : low_(t.low), high_(t.high), min_chain_(options.min_chain_edgels), s_(s), out_(out) {
    for (int k = 0; k < 8; ++k) {
      offset_[k] = static_cast<std::ptrdiff_t>(kNeighbourDy[k]) * s.width + kNeighbourDx[k];
    }
  }

  void Run() {
    const int w = s_.width;
    const int h = s_.height;
    for (int y = kGradientBorder; y < h - kGradientBorder; ++y) {
      for (int x = kGradientBorder; x < w - kGradientBorder; ++x) {
        const int32_t i = y * w + x;
        if (s_.state[i] != kMaximum || s_.mag[i] < high_) continue;
        TraceFrom(i);
        // Maxima connected to the chains just traced (hysteresis) start chains of their own.
        while (!s_.stack.empty()) {
          const int32_t j = s_.stack.back();
          s_.stack.pop_back();
          if (s_.state[j] == kQueued) TraceFrom(j);
        }
      }
    }
  }

 private:
  bool Available(int32_t i) const {
    const uint8_t st = s_.state[i];
    return (st == kMaximum || st == kQueued) && s_.mag[i] >= low_;
  }

  // Tangent of the edge at pixel i (perpendicular to the gradient), unit length.
  void Tangent(int32_t i, float& tx, float& ty) const {
    const float gx = s_.gx[i];
    const float gy = s_.gy[i];
    const float inv = 1.0f / std::max(1.0f, std::sqrt(gx * gx + gy * gy));
    tx = -gy * inv;
    ty = gx * inv;
  }

  // Walks from `start` along (tx, ty), appending the pixels to s_.walk.
  void Walk(int32_t start, float tx, float ty) {
    int32_t cur = start;
    for (;;) {
      int best = -1;
      float best_score = kMinStepAlignment;
      for (int k = 0; k < 8; ++k) {
        const int32_t n = cur + static_cast<int32_t>(offset_[k]);
        if (!Available(n)) continue;
        const float score = kNeighbourUx[k] * tx + kNeighbourUy[k] * ty;
        if (score > best_score) {
          best_score = score;
          best = k;
        }
      }
      if (best < 0) return;
      cur += static_cast<int32_t>(offset_[best]);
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
    // Hysteresis: every available maximum touching this chain is connected to a strong edgel.
    for (const int32_t p : s_.walk) {
      for (int k = 0; k < 8; ++k) {
        const int32_t n = p + static_cast<int32_t>(offset_[k]);
        if (s_.state[n] == kMaximum && s_.mag[n] >= low_) {
          s_.state[n] = kQueued;
          s_.stack.push_back(n);
        }
      }
    }
    if (static_cast<int>(s_.walk.size()) < min_chain_) return;
    for (const int32_t p : s_.walk) EmitEdgel(p);
    out_.chain_end.push_back(static_cast<uint32_t>(out_.x.size()));
  }

  // Sub-pixel position: the vertex of the parabola through |g| at the pixel and its two
  // neighbours along the quantised gradient direction.
  void EmitEdgel(int32_t p) {
    const int w = s_.width;
    const Offset o = GradientSector(s_.gx[p], s_.gy[p]);
    const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(o.dy) * w + o.dx;
    const float ma = s_.mag[p - step];
    const float m0 = s_.mag[p];
    const float mb = s_.mag[p + step];
    const float denom = ma - 2.0f * m0 + mb;
    float delta = denom < 0.0f ? 0.5f * (ma - mb) / denom : 0.0f;
    delta = std::clamp(delta, -0.5f, 0.5f);
    out_.x.push_back(static_cast<float>(p % w) + delta * static_cast<float>(o.dx));
    out_.y.push_back(static_cast<float>(p / w) + delta * static_cast<float>(o.dy));
  }

  uint16_t low_;
  uint16_t high_;
  int min_chain_;
  std::ptrdiff_t offset_[8];
  EdgeScratch& s_;
  EdgelChains& out_;
};

}  // namespace

void LinkEdges(HysteresisThresholds thresholds, const EdgeOptions& options, EdgeScratch& scratch,
               EdgelChains& chains) {
  chains.Clear();
  scratch.stack.clear();
  Linker(thresholds, options, scratch, chains).Run();
}

}  // namespace gestalt
