// peer_ellipses: runs one ellipse detector -- ours or an OpenCV peer -- over
// images and writes one detector-output JSON per image (shared/eval/README.md, ellipses in
// gestalts.ellipses), so that bench/run_ellipse_comparison.sh can score every detector with
// shared/eval/evaluate_ellipses.py.
//
//   peer_ellipses --detector {gestalt,edcircles} --out DIR [--repeat N] [--set NAME=VALUE]...
//                 IMAGES_OR_DIR...
//
// The conditions are those of bench/tools/peer_lines.cc: the file is decoded by pipeline
// ReadImageFile() and turned grey by ToGray8() (cv::COLOR_BGR2GRAY weights), the detector runs
// on one thread (cv::setNumThreads(1)), and only the detection call is timed: one warm-up run,
// then elapsed_ms is the median of --repeat runs. EDCircles runs with its default parameters:
// createEdgeDrawing(), detectEdges + detectEllipses (the timed call is both).
//
// Output: each ellipse is [cx, cy, a, b, angle_deg] -- semi-axes with a >= b, the a-axis'
// direction in degrees from +x toward +y in [0, 180), 0-based pixel centres. EDCircles' raw
// Vec6d is converted by bench/tools/edcircles_convert.h, which says what the six values are;
// bench/tools/peer_ellipses_test.cc checks that reading on drawn ellipses.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/ximgproc/edge_drawing.hpp>
#include <string>
#include <vector>

#include "bench/tools/edcircles_convert.h"
#include "bench/tools/peer_common.h"
#include "engine/low_level.h"
#include "pipeline/image_io.h"
#include "tools/detect_command.h"
#include "tools/result_writer.h"

namespace gestalt {
namespace {

namespace fs = std::filesystem;

// An ellipse detector behind one interface: Detect() is the timed call, the rest is not.
class EllipseDetector {
 public:
  virtual ~EllipseDetector() = default;
  // Detects the ellipses of `gray` (CV_8UC1).
  virtual void Detect(const cv::Mat& gray) = 0;
  // The ellipses of the last Detect(), in PeerEllipse's convention (edcircles_convert.h).
  virtual std::vector<PeerEllipse> Ellipses() const = 0;
  // Detector-specific figures for the result's "summary".
  virtual nlohmann::json Summary() const = 0;
};

// EDCircles (Akinlar and Topal 2013) as opencv_contrib's EdgeDrawing implements it.
class EdCirclesDetector final : public EllipseDetector {
 public:
  void Detect(const cv::Mat& gray) override {
    ed_->detectEdges(gray);
    ed_->detectEllipses(raw_);
  }
  std::vector<PeerEllipse> Ellipses() const override {
    std::vector<PeerEllipse> out;
    out.reserve(raw_.size());
    for (const cv::Vec6d& v : raw_) {
      const PeerEllipse e = FromEdCircles(v);
      if (IsValid(e)) out.push_back(e);
    }
    return out;
  }
  nlohmann::json Summary() const override {
    // Circles come as (xc, yc, r, 0, 0, 0), ellipses as (xc, yc, 0, a, b, theta).
    const auto circles =
        std::count_if(raw_.begin(), raw_.end(), [](const cv::Vec6d& v) { return v[2] > 0; });
    const std::size_t valid = Ellipses().size();
    return {{"raw", raw_.size()},
            {"raw_circles", circles},
            {"raw_ellipses", raw_.size() - static_cast<std::size_t>(circles)},
            {"dropped_invalid", raw_.size() - valid}};
  }

 private:
  cv::Ptr<cv::ximgproc::EdgeDrawing> ed_ = cv::ximgproc::createEdgeDrawing();
  std::vector<cv::Vec6d> raw_;
};

// Ours: the whole low-level stage (engine/low_level.h phases, one thread; the ellipse test
// reads the edgel noise that the line branch measures). curves_ms, in the summary, is the
// curve branch alone (arcs, groups and ellipses) of the last run.
class GestaltEllipseDetector final : public EllipseDetector {
 public:
  explicit GestaltEllipseDetector(const LowLevelOptions& options) : options_(options) {}
  void Detect(const cv::Mat& gray) override {
    const ImageView<const uint8_t> view = ViewOf(gray);
    frame_.Prepare(view.width, view.height);
    for (int b = 0; b < frame_.BandCount(); ++b) frame_.GradientBand(view, options_, b);
    for (int b = 0; b < frame_.BandCount(); ++b) frame_.SuppressBand(options_, b);
    frame_.LinkEdges(options_);
    // The line branch: the ellipse test reads the edgel noise measured on the lines.
    for (int c = 0; c < frame_.ChainChunkCount(); ++c) frame_.SplitChainChunk(options_, c);
    frame_.CollectPieces(options_);
    for (int c = 0; c < frame_.LineChunkCount(); ++c) frame_.FitLineChunk(c);
    frame_.FinishLines(options_);
    const auto start = std::chrono::steady_clock::now();
    for (int c = 0; c < frame_.ChainChunkCount(); ++c) frame_.CutArcChunk(options_, c);
    frame_.CollectArcs(options_);
    for (int c = 0; c < frame_.ArcChunkCount(); ++c) frame_.FitArcChunk(c);
    frame_.FindEllipses(options_);
    curves_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  std::vector<PeerEllipse> Ellipses() const override {
    std::vector<PeerEllipse> out;
    const EllipseStore& store = frame_.ellipses();
    for (uint32_t i = 0; i < store.Size(); ++i) {
      const EllipseId id(i);
      if (!store.reported(id)) continue;
      const Ellipse& e = store.ellipse(id);
      out.push_back({e.cx, e.cy, e.a, e.b, e.angle * 180.0 / std::numbers::pi});
    }
    return out;
  }
  nlohmann::json Summary() const override {
    const EllipseSummary& s = frame_.summary().ellipses;
    // Per reported ellipse, in gestalts.ellipses order: [support, coverage, score, arcs, rms].
    nlohmann::json details = nlohmann::json::array();
    const EllipseStore& store = frame_.ellipses();
    for (uint32_t i = 0; i < store.Size(); ++i) {
      const EllipseId id(i);
      if (!store.reported(id)) continue;
      details.push_back({store.support(id), store.coverage(id), store.score(id),
                         store.arcs(id).size(), store.rms(id)});
    }
    return {{"ellipse_details", std::move(details)},
            {"arcs", frame_.summary().arcs},
            {"noise_px", s.noise_px},
            {"arc_junctions", s.arc_junctions},
            {"groups", s.groups},
            {"candidates", s.candidates},
            {"ellipses", s.ellipses},
            {"curves_ms", std::round(curves_ms_ * 1000.0) / 1000.0}};
  }

 private:
  LowLevelOptions options_;
  LowLevelFrame frame_;
  double curves_ms_ = 0;
};

// The detector names --detector accepts, in MakeDetector's order.
const std::vector<std::string>& DetectorNames() {
  static const std::vector<std::string> names = {"gestalt", "edcircles"};
  return names;
}

std::unique_ptr<EllipseDetector> MakeDetector(const std::string& name,
                                              const LowLevelOptions& options) {
  if (name == "edcircles") return std::make_unique<EdCirclesDetector>();
  if (name == "gestalt") return std::make_unique<GestaltEllipseDetector>(options);
  return nullptr;
}

using peer::ExpandInputs;
using peer::Median;
using peer::TimeDetect;

double Round2(double v) { return std::round(v * 100.0) / 100.0; }

// The result document: ResultJson's header, shapes and summary, with gestalts.ellipses in
// place of gestalts.lines.
nlohmann::json EllipseResultJson(const ResultHeader& header,
                                 const std::vector<PeerEllipse>& ellipses,
                                 const nlohmann::json& summary) {
  nlohmann::json doc = ResultJson(header, {}, summary);
  nlohmann::json array = nlohmann::json::array();
  for (const PeerEllipse& e : ellipses) {
    array.push_back({Round2(e.cx), Round2(e.cy), Round2(e.a), Round2(e.b), Round2(e.angle_deg)});
  }
  doc["gestalts"] = {{"ellipses", std::move(array)}};
  return doc;
}

int Run(const std::string& detector_name, const fs::path& out_dir, int repeat,
        const std::vector<std::string>& inputs, const std::vector<std::string>& settings) {
  cv::setNumThreads(1);
  StreamOptions options;
  for (const std::string& setting : settings) {
    if (Status s = ApplySetting(setting, options); !s.ok()) {
      std::fprintf(stderr, "peer_ellipses: error: %s\n", s.message().c_str());
      return 2;
    }
  }
  std::unique_ptr<EllipseDetector> detector = MakeDetector(detector_name, options.low_level);
  if (detector == nullptr) {
    std::fprintf(stderr, "peer_ellipses: error: unknown detector %s\n", detector_name.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir, ec)) {
    std::fprintf(stderr, "peer_ellipses: error: cannot create %s\n", out_dir.string().c_str());
    return 1;
  }
  const std::vector<fs::path> paths = ExpandInputs(inputs);
  if (paths.empty()) {
    std::fprintf(stderr, "peer_ellipses: error: no images in the inputs\n");
    return 2;
  }
  const ImageLimits limits;
  std::vector<uint8_t> bytes;
  cv::Mat image;
  cv::Mat gray;
  std::vector<double> runs;
  std::vector<double> image_ms;
  std::size_t total_ellipses = 0;
  int failures = 0;
  for (const fs::path& path : paths) {
    Status s = ReadImageFile(path, limits, bytes, image);
    if (s.ok()) s = ToGray8(image, gray);
    if (!s.ok()) {
      std::fprintf(stderr, "peer_ellipses: error: %s: %s\n", path.string().c_str(),
                   s.message().c_str());
      ++failures;
      continue;
    }
    TimeDetect(*detector, gray);  // warm-up: caches, first allocations
    runs.clear();
    for (int r = 0; r < repeat; ++r) runs.push_back(TimeDetect(*detector, gray));
    const double ms = Median(runs);
    image_ms.push_back(ms);

    const std::vector<PeerEllipse> ellipses = detector->Ellipses();
    total_ellipses += ellipses.size();
    nlohmann::json summary = detector->Summary();
    summary["detector"] = detector_name;
    summary["repeat"] = repeat;
    const ResultHeader header{path.filename().string(), gray.cols, gray.rows, std::nullopt, ms};
    const fs::path out = out_dir / (path.stem().string() + ".json");
    s = WriteJson(out, EllipseResultJson(header, ellipses, summary));
    if (!s.ok()) {
      std::fprintf(stderr, "peer_ellipses: error: %s\n", s.message().c_str());
      ++failures;
    }
  }
  double mean = 0;
  for (const double ms : image_ms) mean += ms;
  if (!image_ms.empty()) mean /= static_cast<double>(image_ms.size());
  std::printf("%s: %zu images, %zu ellipses, median %.3f ms, mean %.3f ms\n", detector_name.c_str(),
              image_ms.size(), total_ellipses, Median(image_ms), mean);
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace gestalt

int main(int argc, char** argv) {
  CLI::App app{"Runs one ellipse detector over images and writes one result JSON each."};
  std::string detector;
  std::string out_dir;
  int repeat = 5;
  std::vector<std::string> inputs;
  app.add_option("--detector", detector, "Ellipse detector")
      ->required()
      ->check(CLI::IsMember(gestalt::DetectorNames()));
  app.add_option("--out", out_dir, "Folder for <stem>.json results")->required();
  app.add_option("--repeat", repeat, "Timed runs per image (median; after one warm-up)")
      ->check(CLI::PositiveNumber);
  std::vector<std::string> settings;
  app.add_option("--set", settings, "NAME=VALUE: a gestalt tuning option (gestalt detect --set)")
      ->allow_extra_args(false);
  app.add_option("inputs", inputs, "Image files or folders")->required();
  CLI11_PARSE(app, argc, argv);
  return gestalt::Run(detector, out_dir, repeat, inputs, settings);
}
