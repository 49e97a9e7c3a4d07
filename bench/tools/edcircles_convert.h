// EDCircles' raw ellipse output (cv::ximgproc::EdgeDrawing::detectEllipses, opencv_contrib
// 4.6) turned into the evaluator's ellipse convention (shared/eval/README.md, "Lines and
// ellipses"): centre, semi-axes a >= b, angle of the a-axis in degrees in [0, 180), measured
// from +x toward +y (y down), 0-based pixel centres.
//
// detectEllipses() writes one cv::Vec6d per ellipse, (xc, yc, r, a, b, theta_deg):
//   * a circle is (xc, yc, r, 0, 0, 0);
//   * an ellipse is (xc, yc, 0, a, b, theta_deg), from EDCircles'
//     ComputeEllipseCenterAndAxisLengths(): theta = atan(B / (A - C)) / 2 of the conic
//     A x^2 + B xy + C y^2 + D x + E y + F = 0, so theta lies in [-45, 45] degrees, and `a` is
//     the semi-axis along theta, `b` the one across it -- the source calls them "semimajor" and
//     "semiminor", but `a` is the shorter one whenever the major axis is more than 45 degrees
//     from +x.
// So the semi-axes are r + a (along theta) and r + b (across), for both kinds; the conversion
// swaps them, turning the angle by 90 degrees, when r + a < r + b. Centres are in EDCircles'
// edge-pixel coordinates, which are 0-based pixel centres, so no shift is applied.
// Checked against ellipses drawn by cv::ellipse at known centres, axes and angles in
// bench/tools/peer_ellipses_test.cc.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <utility>

namespace gestalt {

// One ellipse in the evaluator's convention (see above).
struct PeerEllipse {
  double cx = 0;
  double cy = 0;
  double a = 0;          // semi-major axis, px
  double b = 0;          // semi-minor axis, px (b <= a)
  double angle_deg = 0;  // direction of the a-axis, degrees from +x toward +y, [0, 180)
};

// EDCircles' (xc, yc, r, a, b, theta_deg) to PeerEllipse. Pure; non-finite input gives
// non-finite fields (the caller drops those, see IsValid).
inline PeerEllipse FromEdCircles(const cv::Vec6d& v) {
  double along = v[2] + v[3];   // semi-axis along theta
  double across = v[2] + v[4];  // semi-axis across theta
  double angle = v[5];
  if (along < across) {
    std::swap(along, across);
    angle += 90;
  }
  angle = std::fmod(angle, 180.0);
  if (angle < 0) angle += 180;
  if (angle >= 180) angle -= 180;  // fmod of a value just below 0 plus 180 rounds to 180
  return {v[0], v[1], along, across, angle};
}

// True when every field is finite and the axes are positive (EDCircles' conic-to-axes step
// can yield NaN for a degenerate fit).
inline bool IsValid(const PeerEllipse& e) {
  return std::isfinite(e.cx) && std::isfinite(e.cy) && std::isfinite(e.a) && std::isfinite(e.b) &&
         std::isfinite(e.angle_deg) && e.b > 0 && e.a >= e.b;
}

}  // namespace gestalt
