// Conic kernels: the direct least-squares ellipse fit of Fitzgibbon, Pilu & Fisher (1999) in
// the numerically stable form of Halir & Flusser (1998), and the conversion of a general conic
// to an ellipse's centre, semi-axes and orientation. Stateless and re-entrant; no heap
// allocation (fixed-size Eigen types only).
//
// Coordinates are image pixels: x to the right, y down. Angles are measured from +x toward +y
// (clockwise on screen, since y points down), in radians.
#pragma once

#include <array>
#include <cstddef>
#include <span>

namespace gestalt {

// An ellipse by its centre, semi-axes and orientation.
struct Ellipse {
  double cx = 0, cy = 0;  // centre, px
  double a = 0, b = 0;    // semi-major and semi-minor axis, px; a >= b > 0
  double angle = 0;       // major axis from +x toward +y, radians in [0, pi);
                          // arbitrary for a circle (a == b)
};

// Fits an ellipse to the points (xs[i], ys[i]) by minimising the algebraic distance under the
// ellipse-specific constraint 4ac - b^2 = 1 (Fitzgibbon et al.), solved as the reduced 3x3
// eigenproblem of Halir & Flusser after centring and scaling the points.
//
// Returns false, leaving `out` unchanged, for fewer than 5 points, for degenerate point sets
// (collinear or coincident points) and when no eigenvector gives a real ellipse. The method is
// ellipse-specific: points on a hyperbola or a parabola still give the nearest ellipse in the
// algebraic sense, never a hyperbola. Requires xs.size() == ys.size().
bool FitEllipseDirect(std::span<const float> xs, std::span<const float> ys, Ellipse& out);

// The moments sum x^p y^q (p + q <= 4) of a point set, in a frame shared by every set that is
// to be combined: (x, y) = ((px - origin_x) * inv_scale, (py - origin_y) * inv_scale) for a
// pixel (px, py). They hold everything the direct fit reads, so the fit to a union of point
// sets (the arcs of a group) costs one Add() per set instead of one pass over the points.
// Pick the frame so that coordinates are O(1) (the image centre and half its larger side).
struct MomentFrame {
  double origin_x = 0, origin_y = 0, inv_scale = 1;
};
struct ConicMoments {
  // m[Index(p, q)] = sum x^p y^q.
  std::array<double, 15> m{};
  static constexpr int Index(int p, int q) { return (p + q) * (p + q + 1) / 2 + q; }
  void Add(const MomentFrame& frame, double px, double py);
  void Add(const ConicMoments& other) {
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += other.m[i];
  }
  double count() const { return m[0]; }
};

// The direct least-squares fit (as FitEllipseDirect) of the points whose moments these are.
// Same results as FitEllipseDirect on the points up to rounding: the moments are re-centred
// on the points' mean and re-scaled to unit RMS radius before the solve.
bool FitEllipseMoments(const ConicMoments& moments, const MomentFrame& frame, Ellipse& out);

// Converts the conic c[0] x^2 + c[1] xy + c[2] y^2 + c[3] x + c[4] y + c[5] = 0 (any overall
// scale and sign) to an ellipse. Returns false, leaving `out` unchanged, unless the conic is
// a real, non-degenerate ellipse (4 c0 c2 - c1^2 > 0 and a non-empty interior).
bool ConicToEllipse(const std::array<double, 6>& conic, Ellipse& out);

}  // namespace gestalt
