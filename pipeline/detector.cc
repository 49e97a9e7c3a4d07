#include "pipeline/detector.h"

#include <algorithm>

namespace gestalt {
namespace {

// One borrowed image as a one-frame source.
class SingleImage final : public FrameSource {
 public:
  explicit SingleImage(const cv::Mat& image) : image_(image) {}
  bool sequential() const override { return false; }
  Status Read(std::size_t index, cv::Mat& image, double&, bool& end) override {
    end = index > 0;
    if (!end) image = image_;  // shares the pixels; nothing is copied
    return Status::Ok();
  }

 private:
  const cv::Mat& image_;
};

StreamOptions OneFrameAtATime(StreamOptions o) {
  o.frames_in_flight = 1;
  return o;
}

}  // namespace

Detector::Detector(const StreamOptions& options)
    : options_(options), processor_(OneFrameAtATime(options)), budget_(options.budget) {}

const Frame& Detector::Detect(const cv::Mat& image) { return Detect(image, budget_); }

const Frame& Detector::Detect(const cv::Mat& image, const Budget& budget) {
  processor_.set_budget(budget);
  SingleImage source(image);
  const Frame* out = nullptr;
  processor_.Run(source, [&](const Frame& f) { out = &f; });
  return *out;  // the pool's only slot: always delivered, with its status
}

std::vector<CubeId> DetectedCubes(const CubeStore& cubes) {
  std::vector<CubeId> ids;
  for (uint32_t i = 0; i < cubes.Size(); ++i) {
    if (!cubes.masked(CubeId(i))) ids.push_back(CubeId(i));
  }
  std::stable_sort(ids.begin(), ids.end(),
                   [&](CubeId a, CubeId b) { return cubes.sig(a) > cubes.sig(b); });
  return ids;
}

std::vector<EllipseId> DetectedEllipses(const Frame& frame) {
  const LineGrouper& g = frame.gestalts.grouper();
  const std::vector<EllipseVerdict>& verdict = frame.ellipse_verdicts.verdict;
  std::vector<EllipseId> ids;
  // A failed frame, or none judged.
  if (!frame.status.ok() || verdict.size() != g.ellipse_count()) return ids;
  for (uint32_t e = 0; e < g.ellipse_count(); ++e) {
    if (IsReported(verdict[e])) ids.push_back(g.ellipse_id(e));
  }
  return ids;
}

std::vector<EllipseId> DetectedEllipses(const EllipseStore& ellipses) {
  // The store is ranked already; masked ones and cap candidates are left out.
  std::vector<EllipseId> ids;
  for (uint32_t i = 0; i < ellipses.Size(); ++i) {
    if (ellipses.reported(EllipseId(i))) ids.push_back(EllipseId(i));
  }
  return ids;
}

}  // namespace gestalt
