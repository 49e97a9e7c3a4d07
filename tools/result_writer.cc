#include "tools/result_writer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <type_traits>

namespace gestalt {
namespace {

// Coordinates are written with 2 decimals (0.01 px is far below the detectors' accuracy).
double Round2(double v) { return std::round(v * 100.0) / 100.0; }

}  // namespace

std::vector<Segment2> SegmentsOf(const LineStore& lines) {
  std::vector<Segment2> out;
  out.reserve(lines.Size());
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const LineId id(i);
    out.push_back({lines.x1(id), lines.y1(id), lines.x2(id), lines.y2(id)});
  }
  return out;
}

nlohmann::json SummaryJson(const LowLevelSummary& s) {
  return {{"maxima", s.maxima},
          {"edgels", s.edgels},
          {"edge_segments", s.segments},
          {"lines", s.lines},
          {"threshold_high", s.thresholds.high},
          {"threshold_low", s.thresholds.low},
          {"p_e", s.p_e},
          {"p_ee", s.p_ee}};
}

nlohmann::json SummaryJson(const LineGroupingSummary& s) {
  return {{"stop", StopReasonName(s.stop)},
          {"cycles", s.cycles},
          {"idle_cycles", s.idle_cycles},
          {"steps", s.steps},
          {"intersections", s.intersections},
          {"collinearities", s.collinearities},
          {"l_junctions", s.l_junctions},
          {"t_junctions", s.t_junctions},
          {"lines", s.lines},
          {"splits", s.splits},
          {"search_lines", s.search_lines},
          {"growable_search_lines", s.growable},
          {"index_bytes", s.index_bytes},
          {"grouping_ms", std::round(s.elapsed_ms * 1000.0) / 1000.0}};
}

nlohmann::json JunctionsJson(const LineGrouper& g) {
  nlohmann::json out = nlohmann::json::array();
  const LineStore& lines = g.lines();
  const auto point = [](float x, float y) { return nlohmann::json::array({Round2(x), Round2(y)}); };
  const auto& c = g.collinearities();
  for (uint32_t i = 0; i < c.Size(); ++i) {
    const CollinearityId id(i);
    out.push_back({{"type", "collinear"},
                   {"point", point(c.x(id), c.y(id))},
                   {"lines", {c.line(id, 0).value, c.line(id, 1).value}},
                   {"gap", Round2(c.gap(id))},
                   {"acc", c.acc(id)},
                   {"sig", c.sig(id)}});
  }
  const auto& l = g.l_junctions();
  for (uint32_t i = 0; i < l.Size(); ++i) {
    const LJunctionId id(i);
    nlohmann::json arms = nlohmann::json::array();
    for (int k = 0; k < 2; ++k) {
      const LineId line = l.line(id, k);
      // From the corner into the arm: away from the end at the junction.
      double dx = lines.x2(line) - lines.x1(line), dy = lines.y2(line) - lines.y1(line);
      const double len = std::max(1e-9, std::hypot(dx, dy));
      const double sign = l.end(id, k) == 0 ? 1.0 : -1.0;
      dx *= sign / len;
      dy *= sign / len;
      arms.push_back({std::round(dx * 1e4) / 1e4, std::round(dy * 1e4) / 1e4});
    }
    out.push_back({{"type", "L"},
                   {"point", point(l.x(id), l.y(id))},
                   {"lines", {l.line(id, 0).value, l.line(id, 1).value}},
                   {"arms", std::move(arms)},
                   {"acc", l.acc(id)},
                   {"sig", l.sig(id)}});
  }
  const auto& t = g.t_junctions();
  for (uint32_t i = 0; i < t.Size(); ++i) {
    const TJunctionId id(i);
    out.push_back({{"type", "T"},
                   {"point", point(t.x(id), t.y(id))},
                   {"lines", {t.line(id, 0).value, t.line(id, 1).value, t.line(id, 2).value}},
                   {"gap", Round2(t.gap(id))},
                   {"acc", t.acc(id)},
                   {"sig", t.sig(id)}});
  }
  return out;
}

nlohmann::json ResultJson(const ResultHeader& header, const std::vector<Segment2>& lines,
                          const nlohmann::json& summary) {
  nlohmann::json line_array = nlohmann::json::array();
  for (const Segment2& l : lines) {
    line_array.push_back({Round2(l.x1), Round2(l.y1), Round2(l.x2), Round2(l.y2)});
  }
  nlohmann::json doc;
  doc["image"] = header.image;
  doc["width"] = header.width;
  doc["height"] = header.height;
  doc["budget_ms"] = header.budget_ms ? nlohmann::json(*header.budget_ms) : nlohmann::json();
  doc["elapsed_ms"] = std::round(header.elapsed_ms * 1000.0) / 1000.0;
  doc["shapes"] = nlohmann::json::array();
  doc["gestalts"] = {{"lines", std::move(line_array)}};
  doc["summary"] = summary;
  return doc;
}

Status WriteJson(const std::filesystem::path& path, const nlohmann::json& doc) {
  std::ofstream out(path);
  if (!out) return NotFound("cannot write " + path.string());
  out << doc.dump() << '\n';
  out.close();
  if (!out) return DataLoss("error while writing " + path.string());
  return Status::Ok();
}

Status WriteOverlay(const std::filesystem::path& path, const cv::Mat& image,
                    const std::vector<Segment2>& lines, const LineGrouper* grouper,
                    const OverlayLayers& layers) {
  cv::Mat bgr;
  cv::Mat eight = image;
  if (image.depth() == CV_16U) image.convertTo(eight, CV_8U, 1.0 / 257.0);
  switch (eight.channels()) {
    case 1:
      cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 4:
      cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR);
      break;
    case 3:
      bgr = eight.clone();
      break;
    default:
      return Unsupported("cannot draw an overlay on this pixel format");
  }
  // Dim the photograph so the lines stand out.
  bgr.convertTo(bgr, -1, 0.6, 0);
  // Sub-pixel drawing: cv::line takes fixed-point coordinates with `shift` fractional bits.
  constexpr int kShift = 4;
  constexpr double kScale = 1 << kShift;
  const auto fixed = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(x * kScale)),
                     static_cast<int>(std::lround(y * kScale)));
  };
  if (grouper != nullptr && layers.search_lines) {
    // The grown part of every search line, from its origin to its tip (pixel centres).
    const SearchLineStore& s = grouper->search_lines();
    for (uint32_t i = 0; i < s.Size(); ++i) {
      const SearchLineId id(i);
      if (s.kind(id) == SearchKind::kEdge || s.drawn(id) < 2) continue;
      const DenseLine& d = s.line(id);
      int32_t x, y;
      d.PixelAt(s.drawn(id) - 1, d.Minor(s.drawn(id) - 1), x, y);
      const cv::Scalar colour =
          IsTangent(s.kind(id)) ? cv::Scalar(200, 120, 0) : cv::Scalar(120, 60, 120);
      cv::line(bgr, fixed(d.x0, d.y0), fixed(x, y), colour, 1, cv::LINE_8, kShift);
    }
  }
  if (layers.lines) {
    for (const Segment2& l : lines) {
      const cv::Point p = fixed(l.x1, l.y1), q = fixed(l.x2, l.y2);
      cv::line(bgr, p, q, cv::Scalar(40, 255, 40), 1, cv::LINE_AA, kShift);
      cv::circle(bgr, p, 1 << kShift, cv::Scalar(0, 80, 255), 1, cv::LINE_AA, kShift);
      cv::circle(bgr, q, 1 << kShift, cv::Scalar(0, 80, 255), 1, cv::LINE_AA, kShift);
    }
  }
  if (grouper != nullptr && layers.junctions) {
    // L: red corner marks, T: yellow, collinearities: blue (only the 200 most significant of
    // each kind, so a dense texture doesn't bury the picture).
    constexpr uint32_t kMaxDrawn = 200;
    const auto draw = [&](const auto& store, cv::Scalar colour, int radius) {
      std::vector<uint32_t> order(store.Size());
      for (uint32_t i = 0; i < store.Size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return store.acc(typename std::decay_t<decltype(store)>::IdType(a)) <
               store.acc(typename std::decay_t<decltype(store)>::IdType(b));
      });
      for (std::size_t k = 0; k < order.size() && k < kMaxDrawn; ++k) {
        const auto id = typename std::decay_t<decltype(store)>::IdType(order[k]);
        cv::circle(bgr, fixed(store.x(id), store.y(id)), radius << kShift, colour, 1, cv::LINE_AA,
                   kShift);
      }
    };
    draw(grouper->collinearities(), cv::Scalar(255, 120, 40), 2);
    draw(grouper->l_junctions(), cv::Scalar(40, 40, 255), 3);
    draw(grouper->t_junctions(), cv::Scalar(0, 230, 255), 4);
  }
  try {
    if (!cv::imwrite(path.string(), bgr)) return NotFound("cannot write " + path.string());
  } catch (const cv::Exception& e) {
    return NotFound("cannot write " + path.string() + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace gestalt
