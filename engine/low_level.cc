#include "engine/low_level.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "kernels/fast_math.h"

namespace gestalt {
namespace {
constexpr float kSqrt2 = 1.41421356f;
// Reference 2.4 seeds rand() once with 2407771; we seed each chain's own stream from it and
// the chain's index, so a chain's arcs do not depend on the other chains or the threads.
constexpr uint64_t kArcSeed = 2407771;
constexpr double kTwoPi = 6.283185307179586;

double WrapPositive(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}
}  // namespace

Status LowLevelOptions::Validate() const {
  if (!(edges.high_factor > 0)) return InvalidArgument("edges.high_factor must be > 0");
  if (!(edges.low_ratio > 0 && edges.low_ratio <= 1))
    return InvalidArgument("edges.low_ratio must be in (0, 1]");
  if (!(edges.min_high_grey >= 0)) return InvalidArgument("edges.min_high_grey must be >= 0");
  if (!(edges.noise_sigmas >= 0)) return InvalidArgument("edges.noise_sigmas must be >= 0");
  if (!(edges.colour_weight >= 0 && edges.colour_weight <= 1))
    return InvalidArgument("edges.colour_weight must be in [0, 1]");
  if (!(edges.min_magnitude_grey >= 0))
    return InvalidArgument("edges.min_magnitude_grey must be >= 0");
  if (edges.min_chain_edgels < 2) return InvalidArgument("edges.min_chain_edgels must be >= 2");
  if (!(lines.split_tolerance_px > 0))
    return InvalidArgument("lines.split_tolerance_px must be > 0");
  if (lines.min_edgels < 2) return InvalidArgument("lines.min_edgels must be >= 2");
  if (!(lines.min_length_px >= 0)) return InvalidArgument("lines.min_length_px must be >= 0");
  if (!(arcs.tolerance_px > 0)) return InvalidArgument("arcs.tolerance_px must be > 0");
  if (arcs.min_edgels < 3) return InvalidArgument("arcs.min_edgels must be >= 3");
  if (arcs.trials < 1) return InvalidArgument("arcs.trials must be >= 1");
  if (!(arcs.min_sagitta_px >= 0)) return InvalidArgument("arcs.min_sagitta_px must be >= 0");
  if (!(ellipses.group_tolerance_px > 0))
    return InvalidArgument("ellipses.group_tolerance_px must be > 0");
  if (!(ellipses.min_support >= 0 && ellipses.min_support <= 1))
    return InvalidArgument("ellipses.min_support must be in [0, 1]");
  if (!(ellipses.min_coverage >= 0 && ellipses.min_coverage <= 1))
    return InvalidArgument("ellipses.min_coverage must be in [0, 1]");
  if (!(ellipses.min_link_gap_px > 0 && ellipses.max_link_gap_px >= ellipses.min_link_gap_px))
    return InvalidArgument("ellipses: need 0 < min_link_gap_px <= max_link_gap_px");
  if (ellipses.links_per_end < 1) return InvalidArgument("ellipses.links_per_end must be >= 1");
  if (ellipses.max_group_arcs < 1) return InvalidArgument("ellipses.max_group_arcs must be >= 1");
  if (!(ellipses.strip_min_width_px > 0 &&
        ellipses.strip_max_width_px >= ellipses.strip_min_width_px))
    return InvalidArgument("ellipses: need 0 < strip_min_width_px <= strip_max_width_px");
  if (!(ellipses.strip_max_angle >= 0 && ellipses.strip_min_overlap >= 0 &&
        ellipses.strip_min_overlap <= 1 && ellipses.strip_min_line_px > 0))
    return InvalidArgument(
        "ellipses: need strip_max_angle >= 0, strip_min_overlap in [0, 1], strip_min_line_px > 0");
  return Status::Ok();
}

void LowLevelFrame::Prepare(int width, int height, bool colour) {
  GESTALT_CHECK(width >= 0 && height >= 0);
  width_ = width;
  height_ = height;
  colour_ = colour;
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  edge_scratch_.Reserve(width, height);
  if (colour) edge_scratch_.ReserveColour();
  band_rows_.resize(static_cast<std::size_t>(BandCount()) * kColourGradientTmpRows *
                    static_cast<std::size_t>(width));
  gray_.resize(pixels);
  band_stats_.resize(static_cast<std::size_t>(BandCount()));
  segments_.Reserve(pixels);
  segments_.Clear();
  breaks_.reserve(pixels);
  // Each line owns >= 2 edgels and consecutive lines share at most one: <= pixels lines.
  keep_.reserve(pixels);
  lines_.Reserve(pixels);
  lines_.Clear();
  line_rms_.reserve(pixels);
  noise_scratch_.reserve(pixels);
  // Arcs own >= 6 edgels each and do not overlap.
  arc_marks_.reserve(pixels);
  arcs_.Reserve(pixels / 6 + 1);
  arcs_.Clear();
  ellipse_finder_.Reserve(pixels / 6 + 1);
  ellipses_.Reserve(pixels / 6 + 1, pixels / 6 + 1);
  ellipses_.Clear();
  summary_ = LowLevelSummary{};
  summary_.width = width;
  summary_.height = height;
}

int LowLevelFrame::BandCount() const { return (height_ + kBandRows - 1) / kBandRows; }

void LowLevelFrame::GradientBand(const LowLevelInput& input, const LowLevelOptions& options,
                                 int band) {
  const RowRange rows{band * kBandRows, std::min(height_, (band + 1) * kBandRows)};
  const std::size_t w = static_cast<std::size_t>(width_);
  const std::size_t tmp_size = kColourGradientTmpRows * w;
  std::span<int16_t> tmp(band_rows_.data() + static_cast<std::size_t>(band) * tmp_size, tmp_size);
  const ImageView<const uint8_t> gray = input.gray;
  if (input.UsesColour(options)) {
    GESTALT_CHECK(colour_);
    ComputeColourGradientRows(gray, input.chroma, options.edges.colour_weight, rows, edge_scratch_,
                              tmp);
  } else {
    ComputeGradientRows(gray, rows, edge_scratch_, tmp);
  }
  // A copy of the band's rows: the Gestalt tree reads grey levels beside lines (the colour
  // factor of junctions, engine/line_grouping.h) after the caller's image may be gone.
  for (int y = rows.begin; y < rows.end; ++y) {
    const uint8_t* src = gray.Row(y);
    std::copy(src, src + w, gray_.data() + static_cast<std::size_t>(y) * w);
  }
}

void LowLevelFrame::SuppressBand(const LowLevelOptions& options, int band) {
  const RowRange rows{band * kBandRows, std::min(height_, (band + 1) * kBandRows)};
  band_stats_[static_cast<std::size_t>(band)] =
      SuppressNonMaximaRows(rows, options.edges, edge_scratch_);
}

void LowLevelFrame::LinkEdges(const LowLevelOptions& options) {
  MaximaStats total;
  for (const MaximaStats& s : band_stats_) total.Add(s);
  summary_.maxima = static_cast<uint32_t>(total.count);
  summary_.thresholds = ComputeThresholds(total, options.edges);
  gestalt::LinkEdges(summary_.thresholds, options.edges, edge_scratch_, segments_.chains());
  summary_.edgels = segments_.EdgelCount();
  summary_.segments = segments_.Size();
  const double area = std::max(1.0, static_cast<double>(width_) * height_);
  summary_.p_e = summary_.edgels / area;
  summary_.p_ee =
      summary_.segments == 0 ? 0.0 : 1.0 - static_cast<double>(summary_.segments) / summary_.edgels;
  breaks_.resize(summary_.edgels);
  arc_marks_.assign(summary_.edgels, 0);
}

int LowLevelFrame::ChainChunkCount() const {
  return (static_cast<int>(segments_.Size()) + kChainsPerChunk - 1) / kChainsPerChunk;
}

void LowLevelFrame::SplitChainChunk(const LowLevelOptions& options, int chunk) {
  const uint32_t begin = static_cast<uint32_t>(chunk) * kChainsPerChunk;
  const uint32_t end = std::min(segments_.Size(), begin + kChainsPerChunk);
  std::span<uint8_t> breaks(breaks_);
  const float min_length = options.lines.min_length_px;
  for (uint32_t s = begin; s < end; ++s) {
    const SegmentId id(s);
    // Edgels are 8-connected, at most sqrt(2) px apart: a chain too short to hold one line
    // of min_length_px is not split (CollectPieces skips it).
    if (static_cast<float>(segments_.EdgelCount(id) - 1) * kSqrt2 < min_length) continue;
    SplitChain(segments_.x(id), segments_.y(id), options.lines.split_tolerance_px,
               breaks.subspan(segments_.Begin(id), segments_.EdgelCount(id)));
  }
}

void LowLevelFrame::CollectPieces(const LowLevelOptions& options) {
  lines_.Clear();
  const uint32_t min_edgels = static_cast<uint32_t>(options.lines.min_edgels);
  const float min_length = options.lines.min_length_px;
  const float min_length2 = min_length * min_length;
  const auto xs = segments_.x();
  const auto ys = segments_.y();
  for (uint32_t s = 0; s < segments_.Size(); ++s) {
    const SegmentId id(s);
    if (static_cast<float>(segments_.EdgelCount(id) - 1) * kSqrt2 < min_length) continue;
    const uint32_t end = segments_.End(id);
    uint32_t first = segments_.Begin(id);
    for (uint32_t i = first + 1; i < end; ++i) {
      if (!breaks_[i]) continue;
      // The fitted line is the projection of the piece's end edgels, never longer than their
      // chord: a piece whose chord is below min_length_px cannot give a line.
      const float dx = xs[i] - xs[first], dy = ys[i] - ys[first];
      if (i - first + 1 >= min_edgels && dx * dx + dy * dy >= min_length2) {
        lines_.Append(id, first, i);
      }
      first = i;
    }
  }
  // Sized here, before the chunks of FitLineChunk run in parallel and write into it. Sized by
  // the first chunk, on a frame with more lines than the last one the resize zeroed the grown
  // part after other chunks had written there.
  line_rms_.resize(lines_.Size());
}

int LowLevelFrame::LineChunkCount() const {
  return (static_cast<int>(lines_.Size()) + kLinesPerChunk - 1) / kLinesPerChunk;
}

void LowLevelFrame::FitLineChunk(int chunk) {
  const uint32_t begin = static_cast<uint32_t>(chunk) * kLinesPerChunk;
  const uint32_t end = std::min(lines_.Size(), begin + kLinesPerChunk);
  const auto xs = segments_.x();
  const auto ys = segments_.y();
  for (uint32_t l = begin; l < end; ++l) {
    const LineId id(l);
    const uint32_t first = lines_.first_edgel(id);
    const uint32_t n = lines_.edgel_count(id);
    const FittedLine f = FitLineTls(xs.subspan(first, n), ys.subspan(first, n));
    lines_.SetGeometry(id, f.x1, f.y1, f.x2, f.y2);
    line_rms_[l] = n >= kNoiseLineEdgels ? f.rms : -1.0f;
  }
}

void LowLevelFrame::FinishLines(const LowLevelOptions& options) {
  // Reference 2.3: sig = -N ln(p_ee), proportional to the number of edgels N.
  const double log_pee = summary_.p_ee > 0 ? std::log(summary_.p_ee) : -1.0;
  // The frame's edgel noise: the median RMS distance of long lines' edgels from their lines.
  noise_scratch_.clear();
  for (const float r : line_rms_) {
    if (r >= 0) noise_scratch_.push_back(r);
  }
  summary_.edgel_noise_px = 0;
  if (!noise_scratch_.empty()) {
    const auto mid =
        noise_scratch_.begin() + static_cast<std::ptrdiff_t>(noise_scratch_.size() / 2);
    std::nth_element(noise_scratch_.begin(), mid, noise_scratch_.end());
    summary_.edgel_noise_px = *mid;
  }
  keep_.resize(lines_.Size());
  for (uint32_t l = 0; l < lines_.Size(); ++l) {
    const LineId id(l);
    keep_[l] = lines_.length(id) >= options.lines.min_length_px;
    lines_.set_significance(
        id, static_cast<float>(-static_cast<double>(lines_.edgel_count(id)) * log_pee));
  }
  lines_.Compact(keep_);
  summary_.lines = lines_.Size();
}

void LowLevelFrame::CutArcChunk(const LowLevelOptions& options, int chunk) {
  if (!options.curves) return;
  const uint32_t begin = static_cast<uint32_t>(chunk) * kChainsPerChunk;
  const uint32_t end = std::min(segments_.Size(), begin + kChainsPerChunk);
  std::span<uint8_t> marks(arc_marks_);
  const uint32_t min_edgels = static_cast<uint32_t>(options.arcs.min_edgels);
  for (uint32_t s = begin; s < end; ++s) {
    const SegmentId id(s);
    if (segments_.EdgelCount(id) < min_edgels) continue;
    const uint64_t seed = kArcSeed * 0x9E3779B97F4A7C15ull + s;
    CutArcs(segments_.x(id), segments_.y(id), options.arcs, seed,
            marks.subspan(segments_.Begin(id), segments_.EdgelCount(id)));
  }
}

void LowLevelFrame::CollectArcs(const LowLevelOptions& options) {
  arcs_.Clear();
  if (!options.curves) return;
  for (uint32_t s = 0; s < segments_.Size(); ++s) {
    const SegmentId id(s);
    uint32_t first = 0;
    for (uint32_t i = segments_.Begin(id); i < segments_.End(id); ++i) {
      if (arc_marks_[i] & kArcFirst) first = i;
      if (arc_marks_[i] & kArcLast) arcs_.Append(id, first, i);
    }
  }
  summary_.arcs = arcs_.Size();
}

int LowLevelFrame::ArcChunkCount() const {
  return (static_cast<int>(arcs_.Size()) + kArcsPerChunk - 1) / kArcsPerChunk;
}

void LowLevelFrame::FitArcChunk(int chunk) {
  const uint32_t begin = static_cast<uint32_t>(chunk) * kArcsPerChunk;
  const uint32_t end = std::min(arcs_.Size(), begin + kArcsPerChunk);
  const auto xs = segments_.x();
  const auto ys = segments_.y();
  const MomentFrame frame{0.5 * width_, 0.5 * height_,
                          2.0 / std::max(1, std::max(width_, height_))};
  const double log_pee = summary_.p_ee > 0 ? std::log(summary_.p_ee) : -1.0;
  for (uint32_t a = begin; a < end; ++a) {
    const ArcId id(a);
    const uint32_t first = arcs_.first_edgel(id), n = arcs_.edgel_count(id);
    const uint32_t last = first + n - 1, mid = first + (n - 1) / 2;
    Circle c;
    if (!FitCircleKasa(xs.subspan(first, n), ys.subspan(first, n), c)) {
      // Collinear within rounding: cannot happen for an arc that passed the sagitta test.
      c = {xs[mid], ys[mid], 1e5};
    }
    ArcGeometry g;
    g.cx = static_cast<float>(c.cx);
    g.cy = static_cast<float>(c.cy);
    g.r = static_cast<float>(c.r);
    const double swept = SweptAngle(c, xs, ys, first, last);  // signed, in edgel order
    const double t_first = std::atan2(ys[first] - c.cy, xs[first] - c.cx);
    const double t_last = std::atan2(ys[last] - c.cy, xs[last] - c.cx);
    // Edgel order runs with increasing angle when the swept angle is positive.
    g.reversed = swept < 0;
    const uint32_t s = g.reversed ? last : first, e = g.reversed ? first : last;
    const double ts = g.reversed ? t_last : t_first, te = g.reversed ? t_first : t_last;
    g.start_angle = static_cast<float>(WrapPositive(ts));
    g.span = static_cast<float>(std::min(kTwoPi, std::abs(swept)));
    g.sx = xs[s];
    g.sy = ys[s];
    g.ex = xs[e];
    g.ey = ys[e];
    g.stx = static_cast<float>(-std::sin(ts));
    g.sty = static_cast<float>(std::cos(ts));
    g.etx = static_cast<float>(-std::sin(te));
    g.ety = static_cast<float>(std::cos(te));
    ConicMoments m;
    double sum2 = 0;
    for (uint32_t i = first; i <= last; ++i) {
      m.Add(frame, xs[i], ys[i]);
      const double d = Hypot(xs[i] - c.cx, ys[i] - c.cy) - c.r;
      sum2 += d * d;
    }
    g.rms = static_cast<float>(std::sqrt(sum2 / n));
    // Reference 2.4: sig = -N ln(p_ee), as for lines.
    arcs_.Set(id, g, m, static_cast<float>(-static_cast<double>(n) * log_pee));
  }
}

void LowLevelFrame::FindEllipses(const LowLevelOptions& options) {
  ellipses_.Clear();
  if (options.curves) {
    ellipse_finder_.Run(segments_, arcs_, lines_, edge_map(), summary_.edgel_noise_px,
                        options.lines.split_tolerance_px, options.ellipses, ellipses_);
  }
  summary_.ellipses = ellipse_finder_.summary();
  if (!options.curves) summary_.ellipses = EllipseSummary{};
}

EdgeMapView LowLevelFrame::edge_map() const {
  // The grey gradient, also when the edges came from the colour one: what reads the gradient
  // after the edges (support, shading, folds) measures grey.
  return {width_,
          height_,
          edge_scratch_.state.data(),
          colour_ ? edge_scratch_.gray_gx.data() : edge_scratch_.gx.data(),
          colour_ ? edge_scratch_.gray_gy.data() : edge_scratch_.gy.data(),
          gray_.data(),
          edge_scratch_.gx.data(),
          edge_scratch_.gy.data()};
}

void RunLowLevelSerial(const LowLevelInput& input, const LowLevelOptions& options,
                       LowLevelFrame& frame) {
  frame.Prepare(input.gray.width, input.gray.height, input.UsesColour(options));
  const int bands = frame.BandCount();
  for (int b = 0; b < bands; ++b) frame.GradientBand(input, options, b);
  for (int b = 0; b < bands; ++b) frame.SuppressBand(options, b);
  frame.LinkEdges(options);
  for (int c = 0; c < frame.ChainChunkCount(); ++c) frame.SplitChainChunk(options, c);
  frame.CollectPieces(options);
  for (int c = 0; c < frame.LineChunkCount(); ++c) frame.FitLineChunk(c);
  frame.FinishLines(options);
  for (int c = 0; c < frame.ChainChunkCount(); ++c) frame.CutArcChunk(options, c);
  frame.CollectArcs(options);
  for (int c = 0; c < frame.ArcChunkCount(); ++c) frame.FitArcChunk(c);
  frame.FindEllipses(options);
}

}  // namespace gestalt
