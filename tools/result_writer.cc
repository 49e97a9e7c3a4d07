#include "tools/result_writer.h"

#include <cmath>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
                    const std::vector<Segment2>& lines) {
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
  for (const Segment2& l : lines) {
    const cv::Point p(static_cast<int>(std::lround(l.x1 * kScale)),
                      static_cast<int>(std::lround(l.y1 * kScale)));
    const cv::Point q(static_cast<int>(std::lround(l.x2 * kScale)),
                      static_cast<int>(std::lround(l.y2 * kScale)));
    cv::line(bgr, p, q, cv::Scalar(40, 255, 40), 1, cv::LINE_AA, kShift);
    cv::circle(bgr, p, 1 << kShift, cv::Scalar(0, 80, 255), 1, cv::LINE_AA, kShift);
    cv::circle(bgr, q, 1 << kShift, cv::Scalar(0, 80, 255), 1, cv::LINE_AA, kShift);
  }
  try {
    if (!cv::imwrite(path.string(), bgr)) return NotFound("cannot write " + path.string());
  } catch (const cv::Exception& e) {
    return NotFound("cannot write " + path.string() + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace gestalt
