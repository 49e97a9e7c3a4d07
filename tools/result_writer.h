// Writing detection results: the detector-output JSON of shared/eval/README.md and PNG
// overlays. Shared by `gestalt detect` and the peer runner in bench/, so every detector's
// output goes through one writer.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/gestalt_tree.h"
#include "engine/line_grouping.h"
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
nlohmann::json SummaryJson(const LineGroupingSummary& s);

// gestalts.junctions: one object per junction, {"type": "L" | "T" | "collinear", "point":
// [x, y], "lines": [...], "acc", "sig", ...}; line ids index the grouper's lines (the lines
// written with them). L: lines [left arm, right arm] and "arms", the unit directions from the
// corner along each arm; collinear: the two lines and "gap"; T: [pole, left bar, right bar].
nlohmann::json JunctionsJson(const LineGrouper& grouper);

// shapes: one {"type": "cube", "score", "outline", "vertices", "hidden_vertex", "parts"} per
// unmasked, valid cube (reference 10: the output is the unmasked Gestalts of the top type);
// score = the cube's significance; outline = convex hull of its 7 visible vertices and the
// estimated hidden one.
nlohmann::json ShapesJson(const GestaltTree& tree);

// gestalts.closures / rectangles / flaps / cubes: every hypothesis with its vertices, the ids
// of its parts, its significance and "masked_by" (id of the stronger hypothesis of the same
// type that masks it, or null).
void AddGestaltsJson(const GestaltTree& tree, nlohmann::json& gestalts);

// Maps a document's geometry from a scaled-down working image back to the input image
// (StreamOptions::max_size): `sx`, `sy` are working pixels per input pixel. Points (pixel
// centres, 0-based) become (x + 0.5) / sx - 0.5 and likewise for y; lengths in pixels (radii,
// semi-axes, gaps) are divided by the mean of the two. Covers every coordinate and pixel
// length of `shapes` and `gestalts`; significances, accidentalness, angles, directions and
// the summary (which describes the working image) are left as they are.
void ToInputPixels(nlohmann::json& doc, double sx, double sy);

// Writes `doc` to `path` (compact, one line). Returns a Status naming
// the problem.
Status WriteJson(const std::filesystem::path& path, const nlohmann::json& doc);

// What an overlay shows (the first panel of the paper's Fig. 8 is lines + search lines +
// junctions).
struct OverlayLayers {
  bool lines = true;
  bool search_lines = false;
  bool junctions = true;
};

// Draws the lines over the image (converted to 8-bit BGR) and writes a PNG. With a grouper,
// also its grown search lines and junctions as `layers` asks.
Status WriteOverlay(const std::filesystem::path& path, const cv::Mat& image,
                    const std::vector<Segment2>& lines, const LineGrouper* grouper = nullptr,
                    const OverlayLayers& layers = {});

// The image as 8-bit BGR, dimmed, with the lines / junctions / search lines drawn.
Status DrawBase(const cv::Mat& image, const std::vector<Segment2>& lines,
                const LineGrouper* grouper, const OverlayLayers& layers, cv::Mat& bgr);

// The four panels of the paper's Fig. 8 in one 2 x 2 PNG: (1) lines, junctions and search
// lines as `layers` asks, (2) the unmasked closures, (3) the unmasked rectangles (and the
// unmasked flaps' shared edges), (4) the detected shapes (unmasked cubes: outline, visible
// edges, estimated hidden vertex).
// With `low_level`, panel (1) also shows the arcs and panel (4) the reported ellipses: those
// `verdicts` reports (the frame's, Frame::ellipse_verdicts), or without it the tree's verdicts
// judged here.
Status WriteOverlayPanels(const std::filesystem::path& path, const cv::Mat& image,
                          const GestaltTree& tree, const OverlayLayers& layers = {},
                          const LowLevelFrame* low_level = nullptr,
                          const EllipseVerdicts* verdicts = nullptr);
// The same four panels into `panels` (2 x the image's size, 8-bit BGR), e.g. for a video.
Status DrawOverlayPanels(const cv::Mat& image, const GestaltTree& tree, const OverlayLayers& layers,
                         cv::Mat& panels, const LowLevelFrame* low_level = nullptr,
                         const EllipseVerdicts* verdicts = nullptr);

// gestalts.arcs as [cx, cy, r, start_deg, span_deg] (the arc runs from start_deg through
// start_deg + span_deg, angles from +x toward +y); gestalts.stage_ellipses (the ellipse
// stage's reported ones, best first) and gestalts.cap_ellipses (its cap candidates) as
// [cx, cy, a, b, angle_deg] (a >= b, angle of the a-axis from +x toward +y in [0, 180));
// gestalts.ellipses, the ellipses the frame reports, with their ids (gestalts.ellipse_ids) and
// the verdicts that changed a stage's report (gestalts.ellipse_verdicts): with `verdicts`
// (GestaltTree::JudgeEllipses of this frame), the stage's ellipses less the cylinders'
// silhouettes, then the confirmed caps; without, the stage's ellipses.
void AddCurvesJson(const LowLevelFrame& low_level, nlohmann::json& gestalts,
                   const EllipseVerdicts* verdicts = nullptr);

}  // namespace gestalt
