#include "engine/low_level.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace gestalt {
namespace {
constexpr float kSqrt2 = 1.41421356f;
}  // namespace

Status LowLevelOptions::Validate() const {
  if (!(edges.high_factor > 0)) return InvalidArgument("edges.high_factor must be > 0");
  if (!(edges.low_ratio > 0 && edges.low_ratio <= 1))
    return InvalidArgument("edges.low_ratio must be in (0, 1]");
  if (!(edges.min_high_grey >= 0)) return InvalidArgument("edges.min_high_grey must be >= 0");
  if (!(edges.noise_sigmas >= 0)) return InvalidArgument("edges.noise_sigmas must be >= 0");
  if (!(edges.min_magnitude_grey >= 0))
    return InvalidArgument("edges.min_magnitude_grey must be >= 0");
  if (edges.min_chain_edgels < 2) return InvalidArgument("edges.min_chain_edgels must be >= 2");
  if (!(lines.split_tolerance_px > 0))
    return InvalidArgument("lines.split_tolerance_px must be > 0");
  if (lines.min_edgels < 2) return InvalidArgument("lines.min_edgels must be >= 2");
  if (!(lines.min_length_px >= 0)) return InvalidArgument("lines.min_length_px must be >= 0");
  return Status::Ok();
}

void LowLevelFrame::Prepare(int width, int height) {
  GESTALT_CHECK(width >= 0 && height >= 0);
  width_ = width;
  height_ = height;
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  edge_scratch_.Reserve(width, height);
  band_rows_.resize(static_cast<std::size_t>(BandCount()) * 2 * static_cast<std::size_t>(width));
  band_stats_.resize(static_cast<std::size_t>(BandCount()));
  segments_.Reserve(pixels);
  segments_.Clear();
  breaks_.reserve(pixels);
  // Each line owns >= 2 edgels and consecutive lines share at most one: <= pixels lines.
  keep_.reserve(pixels);
  lines_.Reserve(pixels);
  lines_.Clear();
  summary_ = LowLevelSummary{};
  summary_.width = width;
  summary_.height = height;
}

int LowLevelFrame::BandCount() const { return (height_ + kBandRows - 1) / kBandRows; }

void LowLevelFrame::GradientBand(ImageView<const uint8_t> gray, int band) {
  const RowRange rows{band * kBandRows, std::min(height_, (band + 1) * kBandRows)};
  const std::size_t w = static_cast<std::size_t>(width_);
  std::span<int16_t> tmp(band_rows_.data() + static_cast<std::size_t>(band) * 2 * w, 2 * w);
  ComputeGradientRows(gray, rows, edge_scratch_, tmp);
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
  }
}

void LowLevelFrame::FinishLines(const LowLevelOptions& options) {
  // Reference 2.3: sig = -N ln(p_ee), proportional to the number of edgels N.
  const double log_pee = summary_.p_ee > 0 ? std::log(summary_.p_ee) : -1.0;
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

void RunLowLevelSerial(ImageView<const uint8_t> gray, const LowLevelOptions& options,
                       LowLevelFrame& frame) {
  frame.Prepare(gray.width, gray.height);
  const int bands = frame.BandCount();
  for (int b = 0; b < bands; ++b) frame.GradientBand(gray, b);
  for (int b = 0; b < bands; ++b) frame.SuppressBand(options, b);
  frame.LinkEdges(options);
  for (int c = 0; c < frame.ChainChunkCount(); ++c) frame.SplitChainChunk(options, c);
  frame.CollectPieces(options);
  for (int c = 0; c < frame.LineChunkCount(); ++c) frame.FitLineChunk(c);
  frame.FinishLines(options);
}

}  // namespace gestalt
