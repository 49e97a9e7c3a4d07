// peer_lines: runs one line-segment detector -- ours or an OpenCV peer -- over images and
// writes one detector-output JSON per image (shared/eval/README.md, segments in
// gestalts.lines), so that bench/run_line_comparison.sh can score all of them with one
// evaluator.
//
//   peer_lines --detector {gestalt,lsd,edlines,fld} --out DIR [--repeat N] IMAGES_OR_DIR...
//
// Same conditions for every detector: the file is decoded by pipeline ReadImageFile() and
// turned grey by ToGray8() (cv::COLOR_BGR2GRAY weights), and runs on one thread
// (cv::setNumThreads(1); gestalt runs engine RunLowLevelSerial into a reused LowLevelFrame).
// Only the detection call is timed: one warm-up run, then elapsed_ms is the median of --repeat
// runs. The peers run with their default parameters: LSD createLineSegmentDetector(
// LSD_REFINE_STD), EDLines createEdgeDrawing() detectEdges + detectLines, FLD
// createFastLineDetector().
//
// Coordinates: all four report 0-based pixel coordinates with pixel centres at integers, the
// convention of kernels/image_view.h, so no shift is applied. Checked on blurred synthetic steps
// at known sub-pixel positions, both contrast polarities: gestalt within 0.03 px; EDLines and
// FLD fit lines to integer edge pixels (unbiased, +-0.5 px quantisation; on an ideal step
// exactly between two pixels their tie-break picks one side, up to 0.5 px); LSD is biased by
// about -0.125 px in x and y (its scale-0.8 resize is centre-aligned but it maps coordinates
// back as x / 0.8), left uncorrected: 16x below the evaluator's 2 px tolerance.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_drawing.hpp>
#include <opencv2/ximgproc/fast_line_detector.hpp>
#include <string>
#include <vector>

#include "bench/tools/peer_common.h"
#include "engine/low_level.h"
#include "pipeline/image_io.h"
#include "tools/result_writer.h"

namespace gestalt {
namespace {

namespace fs = std::filesystem;

// A line detector behind one interface: Detect() is the timed call, the rest is not.
class LineDetector {
 public:
  virtual ~LineDetector() = default;
  // Detects the segments of `gray` (CV_8UC1).
  virtual void Detect(const cv::Mat& gray) = 0;
  // The segments of the last Detect().
  virtual std::vector<Segment2> Segments() const = 0;
  // Detector-specific figures for the result's "summary".
  virtual nlohmann::json Summary() const = 0;
};

class GestaltDetector final : public LineDetector {
 public:
  explicit GestaltDetector(const LowLevelOptions& options) : options_(options) {}
  void Detect(const cv::Mat& gray) override { RunLowLevelSerial(ViewOf(gray), options_, frame_); }
  std::vector<Segment2> Segments() const override { return SegmentsOf(frame_.lines()); }
  nlohmann::json Summary() const override { return SummaryJson(frame_.summary()); }

 private:
  LowLevelOptions options_;
  LowLevelFrame frame_;
};

// The OpenCV detectors all return cv::Vec4f (x1, y1, x2, y2).
class OpenCvDetector : public LineDetector {
 public:
  std::vector<Segment2> Segments() const override {
    std::vector<Segment2> out;
    out.reserve(lines_.size());
    for (const cv::Vec4f& l : lines_) out.push_back({l[0], l[1], l[2], l[3]});
    return out;
  }
  nlohmann::json Summary() const override { return {{"lines", lines_.size()}}; }

 protected:
  std::vector<cv::Vec4f> lines_;
};

class LsdDetector final : public OpenCvDetector {
 public:
  void Detect(const cv::Mat& gray) override { lsd_->detect(gray, lines_); }

 private:
  cv::Ptr<cv::LineSegmentDetector> lsd_ = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
};

class EdLinesDetector final : public OpenCvDetector {
 public:
  void Detect(const cv::Mat& gray) override {
    ed_->detectEdges(gray);
    ed_->detectLines(lines_);
  }

 private:
  cv::Ptr<cv::ximgproc::EdgeDrawing> ed_ = cv::ximgproc::createEdgeDrawing();
};

class FldDetector final : public OpenCvDetector {
 public:
  void Detect(const cv::Mat& gray) override { fld_->detect(gray, lines_); }

 private:
  cv::Ptr<cv::ximgproc::FastLineDetector> fld_ = cv::ximgproc::createFastLineDetector();
};

std::unique_ptr<LineDetector> MakeDetector(const std::string& name,
                                           const LowLevelOptions& gestalt_options) {
  if (name == "gestalt") return std::make_unique<GestaltDetector>(gestalt_options);
  if (name == "lsd") return std::make_unique<LsdDetector>();
  if (name == "edlines") return std::make_unique<EdLinesDetector>();
  if (name == "fld") return std::make_unique<FldDetector>();
  return nullptr;
}

using peer::ExpandInputs;
using peer::Median;
using peer::TimeDetect;

int Run(const std::string& detector_name, const LowLevelOptions& gestalt_options,
        const fs::path& out_dir, int repeat, const std::vector<std::string>& inputs) {
  cv::setNumThreads(1);
  if (Status s = gestalt_options.Validate(); !s.ok()) {
    std::fprintf(stderr, "peer_lines: error: %s\n", s.message().c_str());
    return 2;
  }
  std::unique_ptr<LineDetector> detector = MakeDetector(detector_name, gestalt_options);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir, ec)) {
    std::fprintf(stderr, "peer_lines: error: cannot create %s\n", out_dir.string().c_str());
    return 1;
  }
  const std::vector<fs::path> paths = ExpandInputs(inputs);
  if (paths.empty()) {
    std::fprintf(stderr, "peer_lines: error: no images in the inputs\n");
    return 2;
  }
  const ImageLimits limits;
  std::vector<uint8_t> bytes;
  cv::Mat image;
  cv::Mat gray;
  std::vector<double> runs;
  std::vector<double> image_ms;
  int failures = 0;
  for (const fs::path& path : paths) {
    Status s = ReadImageFile(path, limits, bytes, image);
    if (s.ok()) s = ToGray8(image, gray);
    if (!s.ok()) {
      std::fprintf(stderr, "peer_lines: error: %s: %s\n", path.string().c_str(),
                   s.message().c_str());
      ++failures;
      continue;
    }
    TimeDetect(*detector, gray);  // warm-up: caches, lazily built tables, first allocations
    runs.clear();
    for (int r = 0; r < repeat; ++r) runs.push_back(TimeDetect(*detector, gray));
    const double ms = Median(runs);
    image_ms.push_back(ms);

    nlohmann::json summary = detector->Summary();
    summary["detector"] = detector_name;
    summary["repeat"] = repeat;
    const ResultHeader header{path.filename().string(), gray.cols, gray.rows, std::nullopt, ms};
    const fs::path out = out_dir / (path.stem().string() + ".json");
    s = WriteJson(out, ResultJson(header, detector->Segments(), summary));
    if (!s.ok()) {
      std::fprintf(stderr, "peer_lines: error: %s\n", s.message().c_str());
      ++failures;
    }
  }
  double mean = 0;
  for (const double ms : image_ms) mean += ms;
  if (!image_ms.empty()) mean /= static_cast<double>(image_ms.size());
  std::printf("%s: %zu images, median %.3f ms, mean %.3f ms\n", detector_name.c_str(),
              image_ms.size(), Median(image_ms), mean);
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace gestalt

int main(int argc, char** argv) {
  CLI::App app{"Runs one line-segment detector over images and writes one result JSON each."};
  std::string detector;
  std::string out_dir;
  int repeat = 5;
  std::vector<std::string> inputs;
  app.add_option("--detector", detector, "Line detector")
      ->required()
      ->check(CLI::IsMember({"gestalt", "lsd", "edlines", "fld"}));
  app.add_option("--out", out_dir, "Folder for <stem>.json results")->required();
  app.add_option("--repeat", repeat, "Timed runs per image (median; after one warm-up)")
      ->check(CLI::PositiveNumber);
  app.add_option("inputs", inputs, "Image files or folders")->required();
  // gestalt's low-level parameters, for sweeps (bench/sweep_line_params.sh); defaults are the
  // library's.
  gestalt::LowLevelOptions o;
  o.curves = false;  // segments only: the peers detect no arcs or ellipses either
  app.add_option("--high-factor", o.edges.high_factor, "gestalt: high = factor x mean maximum")
      ->capture_default_str();
  app.add_option("--low-ratio", o.edges.low_ratio, "gestalt: low = ratio x high")
      ->capture_default_str();
  app.add_option("--noise-sigmas", o.edges.noise_sigmas, "gestalt: high >= k x noise sigma")
      ->capture_default_str();
  app.add_option("--split-tolerance", o.lines.split_tolerance_px, "gestalt: split deviation px")
      ->capture_default_str();
  app.add_option("--min-length", o.lines.min_length_px, "gestalt: shortest line, px")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return gestalt::Run(detector, o, out_dir, repeat, inputs);
}
