// Detector: the library's front door for one image at a time.
//
//   gestalt::Detector detector;                        // options: budget, threads, ...
//   const gestalt::Frame& f = detector.Detect(image);  // any 8/16-bit, 1/3/4-channel cv::Mat
//   for (gestalt::CubeId c : gestalt::DetectedCubes(f.gestalts.cubes())) { ... }
//   for (gestalt::EllipseId e : gestalt::DetectedEllipses(f)) { ... }
//
// Detect() runs the whole pipeline (grey, edges, lines, the anytime Gestalt loop) on the
// calling thread plus the detector's own worker threads, within the options' budget, and
// returns the frame: its status, lines, junctions and every Gestalt hypothesis, valid until
// the next call. The detector keeps its buffers, so a robot calling it per camera frame
// allocates nothing once the image size has been seen. With StreamOptions::max_size set
// (`gestalt detect` uses 960), larger images are detected on a scaled-down copy and the
// frame's coordinates are the copy's: Frame::scale_x / scale_y map them back. For a sequence
// of frames that should overlap on several cores, use StreamProcessor (pipeline/stream.h);
// for hypotheses as they appear, set StreamOptions::observer.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/stream.h"

namespace gestalt {

class Detector {
 public:
  explicit Detector(const StreamOptions& options = {});
  const Frame& Detect(const cv::Mat& image);
  // The same with another budget for this image.
  const Frame& Detect(const cv::Mat& image, const Budget& budget);
  const StreamOptions& options() const { return options_; }

 private:
  StreamOptions options_;
  StreamProcessor processor_;
  Budget budget_;
};

// The detected cubes: valid and unmasked, strongest first (what `shapes` lists).
std::vector<CubeId> DetectedCubes(const CubeStore& cubes);
// The frame's ellipses after the cylinders' verdicts (what gestalts.ellipses lists, in its
// order: the stage's ellipses best first, then the confirmed caps); ids of the store
// f.low_level.ellipses().
std::vector<EllipseId> DetectedEllipses(const Frame& frame);
// The ellipse stage's own: unmasked, no cap candidates, best first (what
// gestalts.stage_ellipses lists).
std::vector<EllipseId> DetectedEllipses(const EllipseStore& ellipses);

}  // namespace gestalt
