// Edge kernels: gradient, non-maximum suppression, image-derived hysteresis thresholds and
// linking of edge pixels into ordered chains of sub-pixel edgels.
//
// All functions are stateless and re-entrant. Per-pixel buffers live in an EdgeScratch the
// caller owns and reuses; the row-band functions (ComputeGradientRows, SuppressNonMaximaRows)
// write only the rows of their band, so disjoint bands may run concurrently. Linking is serial.
// Coordinates follow kernels/image_view.h (pixel centres at integers).
//
// Reference: vs3-algorithms.md section 2.1 (Matas/Deriche gradient, NMS, automatic hysteresis
// thresholds, linking). We differ where noted in the .cc: a binomial-smoothed Sobel operator
// instead of the recursive Deriche filter, and linking that follows the edge instead of
// building a pixel graph.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/image_view.h"

namespace gestalt {

// Gradient operator support: 5x5 (binomial [1 4 6 4 1] smoothing times derivative
// [-1 -2 0 2 1]); the outermost kBorder rows/columns get zero gradient.
inline constexpr int kGradientBorder = 2;
// Gradient magnitude of an ideal step edge of one grey level: 16 (sum of the smoothing taps) x
// 3 (response of the derivative taps to a unit step). A 255 step gives 12240, so gradient
// components fit in int16 and magnitudes in uint16.
inline constexpr int kGradientScale = 48;

struct EdgeOptions {
  // Edges also from the chromaticity gradient when the input has colour (LowLevelInput; see
  // ComputeColourGradientRows). Not in the reference, which works on grey. Off: on the
  // cluttered renders it finds more box edges (lines along 0.678 -> 0.714 of them) and cubes
  // (+6 or 7 of about 32 over three seeds), but elsewhere it adds false cubes, and loses
  // cylinders and ellipses (Prasad F 0.742 -> 0.713; docs/RESULTS.md, "Colour edges").
  bool colour = false;
  // A chroma plane's gradient magnitude counts times this weight against the grey one. Of 0.5,
  // 0.7 and 1, 0.5 lost least on the plain-floor sequence (docs/RESULTS.md, "Colour edges").
  float colour_weight = 0.5f;
  // High hysteresis threshold = high_factor x mean magnitude of the non-maximum-suppressed
  // pixels. Reference 2.1 uses 1.0; 0.7 recovers fainter straight edges (recall +3 points on
  // the York Urban train split at equal precision; sweep in docs/RESULTS.md).
  float high_factor = 0.7f;
  // Low threshold = low_ratio x high. Reference 2.1 uses 1/10; with the lower high threshold,
  // 1/2 keeps chains from wandering into texture (York Urban: precision +2 points).
  float low_ratio = 0.5f;
  // Floor for the high threshold, as a step contrast in grey levels: keeps flat or nearly flat
  // images from turning sensor and JPEG noise into edges (LSD's quantisation-noise bound is ~5.2).
  float min_high_grey = 4.0f;
  // Floor for the high threshold in units of the gradient noise sigma, estimated from the
  // lower quartile of the magnitudes (the Rayleigh quartile is 0.759 sigma). Pure Gaussian
  // noise exceeds 5 sigma with probability exp(-12.5) ~ 4e-6 per pixel, so a flat noisy image
  // gets almost no seeds: without this floor the mean-of-maxima rule turns noise into edges
  // (a 1280x960 image of sigma 3 noise: 637 lines; with it: 0). Costs nothing on York Urban.
  float noise_sigmas = 5.0f;
  // Floor for any suppressed maximum to count at all, as a step contrast in grey levels (one
  // grey level is the quantisation step of 8-bit input).
  float min_magnitude_grey = 1.0f;
  // Chains with fewer edgels are dropped (reference: isolated pixels and pairs are not emitted).
  int min_chain_edgels = 3;
};

// Per-pixel buffers for one image size. Reserve() allocates only when the size grows.
struct EdgeScratch {
  int width = 0;
  int height = 0;
  std::vector<int16_t> gx;  // d/dx, kGradientScale x grey level per pixel
  std::vector<int16_t> gy;  // d/dy
  // The grey gradient, kept here when gx / gy hold the colour one (ComputeColourGradientRows):
  // what reads grey shading and folds after the edges (the Gestalt tree) reads these.
  std::vector<int16_t> gray_gx;
  std::vector<int16_t> gray_gy;
  std::vector<uint16_t> mag;   // rounded |g|
  std::vector<uint8_t> state;  // per pixel: see EdgelState in edges.cc
  std::vector<int32_t> stack;  // linking work list (pixel indices), width x height
  std::vector<int32_t> walk;   // one walk direction of the current chain (pixel indices)
  void Reserve(int w, int h);
  // Also sizes gray_gx / gray_gy, for ComputeColourGradientRows.
  void ReserveColour();
};

// Histogram of the gradient magnitude of a sample of pixels, for the noise estimate:
// kNoiseBinWidth magnitude units (1/3 grey level of step contrast) per bin; larger values
// fall into the last bin (the median of a natural image's magnitudes is far below it).
inline constexpr int kNoiseBins = 512;
inline constexpr int kNoiseBinWidth = 16;
// Every kNoiseSampleStep-th pixel of every kNoiseSampleStep-th row is sampled (1/16 of the
// image: tens of thousands of samples at VGA, at negligible cost).
inline constexpr int kNoiseSampleStep = 4;

// Statistics of one band: sum and count of the suppressed maxima and the magnitude sample
// histogram. Integers only, so pooling bands in any order gives the same result.
struct MaximaStats {
  uint64_t sum = 0;
  uint64_t count = 0;
  std::array<uint32_t, kNoiseBins> histogram{};
  void Add(const MaximaStats& o) {
    sum += o.sum;
    count += o.count;
    for (int i = 0; i < kNoiseBins; ++i) histogram[i] += o.histogram[i];
  }
};

struct HysteresisThresholds {
  uint16_t high = 0;  // magnitude units (kGradientScale x grey level)
  uint16_t low = 0;
};

// Gradient of rows [rows.begin, rows.end) of `gray` into scratch.gx/gy/mag. `row_tmp` is the
// band's own temporary (at least 2 x width values), so concurrent bands never share it.
void ComputeGradientRows(ImageView<const uint8_t> gray, RowRange rows, EdgeScratch& scratch,
                         std::span<int16_t> row_tmp);

// Temporaries ComputeColourGradientRows needs per band, in rows of width values.
inline constexpr std::size_t kColourGradientTmpRows = 5;

// The gradient of rows `rows` of one image from its grey image and two chroma planes of the
// same size (pipeline/image_io.h ChromaPlanes) into gx / gy / mag: per pixel, the grey
// gradient, or the gradient of a chroma plane whose magnitude times colour_weight (in [0, 1])
// is larger, with that weighted magnitude. Edges between colours of nearly equal luminance,
// which the grey gradient misses, keep the contrast of the chroma that tells them apart. The
// grey gradient goes to gray_gx / gray_gy (call scratch.ReserveColour() first). `row_tmp`: at
// least kColourGradientTmpRows x width values.
void ComputeColourGradientRows(ImageView<const uint8_t> gray,
                               std::span<const ImageView<const uint8_t>, 2> chroma,
                               float colour_weight, RowRange rows, EdgeScratch& scratch,
                               std::span<int16_t> row_tmp);

// Marks the local maxima of |g| along the gradient direction in rows `rows` (needs the
// gradient of rows rows.begin-1 .. rows.end). Returns the band's statistics.
MaximaStats SuppressNonMaximaRows(RowRange rows, const EdgeOptions& options, EdgeScratch& scratch);

// The automatic thresholds of reference 2.1 from the pooled statistics.
HysteresisThresholds ComputeThresholds(const MaximaStats& stats, const EdgeOptions& options);

// Output of linking: edgels (sub-pixel positions and gradient direction) and, per chain, the
// index one past its last edgel. Capacity is reserved by the caller; linking never grows it
// beyond width x height edgels.
struct EdgelChains {
  std::vector<float> x;
  std::vector<float> y;
  std::vector<uint32_t> chain_end;  // chain c covers [chain_end[c-1], chain_end[c])
  void Clear();
  void Reserve(std::size_t edgels, std::size_t chains);
  std::size_t ChainCount() const { return chain_end.size(); }
  std::size_t ChainBegin(std::size_t c) const { return c == 0 ? 0 : chain_end[c - 1]; }
};

// After LinkEdges(), EdgeScratch::state holds this value exactly at the pixels taken by a
// chain (every edge pixel; the stages after linking read the edge map through it).
inline constexpr uint8_t kEdgePixelState = 4;

// Hysteresis and linking: every maximum >= high seeds a chain; the chain follows connected
// maxima >= low in both directions; maxima connected to a chain but not taken by it start
// chains of their own (so the set of kept pixels is exactly the hysteresis result).
// Deterministic: seeds are visited in raster order.
void LinkEdges(HysteresisThresholds thresholds, const EdgeOptions& options, EdgeScratch& scratch,
               EdgelChains& chains);

}  // namespace gestalt
