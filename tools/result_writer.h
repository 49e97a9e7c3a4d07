// Writing detection results: the detector-output JSON of shared/eval/README.md and PNG
// overlays. Shared by `gestalt detect` and the peer runner in bench/, so every detector's
// output goes through one writer.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "engine/lines.h"
#include "engine/low_level.h"
#include "engine/status.h"

namespace gestalt {

// A plain segment [x1, y1, x2, y2] in pixel-centre coordinates.
struct Segment2 {
  float x1, y1, x2, y2;
};

std::vector<Segment2> SegmentsOf(const LineStore& lines);

struct ResultHeader {
  std::string image;  // file name
  int width = 0;
  int height = 0;
  std::optional<double> budget_ms;  // null in the JSON when absent
  double elapsed_ms = 0;
};

// The document for one image: shapes (none yet), gestalts.lines and the detector's summary.
nlohmann::json ResultJson(const ResultHeader& header, const std::vector<Segment2>& lines,
                          const nlohmann::json& summary);

nlohmann::json SummaryJson(const LowLevelSummary& s);

// Writes `doc` to `path` (compact, one line). Returns a Status naming
// the problem.
Status WriteJson(const std::filesystem::path& path, const nlohmann::json& doc);

// Draws the lines over the image (converted to 8-bit BGR) and writes a PNG.
Status WriteOverlay(const std::filesystem::path& path, const cv::Mat& image,
                    const std::vector<Segment2>& lines);

}  // namespace gestalt
