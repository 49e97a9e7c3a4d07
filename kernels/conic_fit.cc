#include "kernels/conic_fit.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "kernels/check.h"
#include "kernels/fast_math.h"

namespace gestalt {
namespace {

// Below this, the normalised point scatter (unit RMS radius, so the determinant of its 2x2
// covariance is at most 1/4) is taken as collinear: float coordinates on a line leave a
// relative determinant around 1e-14.
constexpr double kMinScatterDeterminant = 1e-10;

}  // namespace

bool ConicToEllipse(const std::array<double, 6>& conic, Ellipse& out) {
  double qa = conic[0], qb = conic[1], qc = conic[2];
  double qd = conic[3], qe = conic[4], qf = conic[5];
  const double disc = 4 * qa * qc - qb * qb;
  if (!(disc > 0) || !std::isfinite(disc)) return false;
  // Make the quadratic form positive definite (trace > 0; the determinant is already > 0).
  if (qa + qc < 0) {
    qa = -qa, qb = -qb, qc = -qc, qd = -qd, qe = -qe, qf = -qf;
  }
  // Centre: the gradient vanishes, [2a b; b 2c] [x; y] = -[d; e].
  const double cx = (qb * qe - 2 * qc * qd) / disc;
  const double cy = (qb * qd - 2 * qa * qe) / disc;
  // Value at the centre: in centred coordinates p^T Q p = -f0, Q = [a b/2; b/2 c].
  const double f0 = qf + 0.5 * (qd * cx + qe * cy);
  if (!(f0 < 0)) return false;  // empty (imaginary) ellipse or a single point
  // Eigenvalues of Q, both positive; the smaller one through the determinant to avoid the
  // cancellation in (trace - root) / 2.
  const double root = Hypot(qa - qc, qb);
  const double lambda_max = 0.5 * (qa + qc + root);
  const double lambda_min = 0.25 * disc / lambda_max;
  // With Q = R(t) diag(l1, l2) R(t)^T: a - c = (l1 - l2) cos 2t and b = (l1 - l2) sin 2t, so
  // atan2(b, a - c) / 2 is the direction of the larger eigenvalue, the minor axis.
  double angle = 0.5 * std::atan2(qb, qa - qc) + 0.5 * std::numbers::pi;
  if (angle >= std::numbers::pi) angle -= std::numbers::pi;
  if (angle < 0) angle += std::numbers::pi;
  Ellipse e;
  e.cx = cx;
  e.cy = cy;
  e.a = std::sqrt(-f0 / lambda_min);
  e.b = std::sqrt(-f0 / lambda_max);
  e.angle = root > 0 ? angle : 0.0;
  if (!std::isfinite(e.cx) || !std::isfinite(e.cy) || !std::isfinite(e.a) || !(e.b > 0)) {
    return false;
  }
  out = e;
  return true;
}

namespace {

// 4ac - b^2 of the unit vector along v (0 for a zero vector).
double Constraint(const Eigen::Vector3d& v) {
  const double norm2 = v.squaredNorm();
  return norm2 > 0 ? (4 * v(0) * v(2) - v(1) * v(1)) / norm2 : 0.0;
}

// The eigenvector of the 3x3 matrix r whose ellipse constraint (Constraint) is largest and
// positive, from the real roots of the characteristic cubic (closed form, one Newton step
// each) and the cross product of two rows of r - lambda I. A general 3x3 eigensolver
// (Hessenberg reduction and QR steps) cost three quarters of the grouping's fits. False when
// a root is (nearly) repeated, so that the cross products vanish, or when no eigenvector
// passes: the caller then takes the general solver.
bool ClosedFormEigenvector(const Eigen::Matrix3d& r, Eigen::Vector3d& out) {
  // lambda^3 + c2 lambda^2 + c1 lambda + c0.
  const double c2 = -r.trace();
  const double c1 = r(0, 0) * r(1, 1) - r(0, 1) * r(1, 0) + r(0, 0) * r(2, 2) - r(0, 2) * r(2, 0) +
                    r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1);
  const double c0 = -r.determinant();
  const double scale2 = r.squaredNorm();
  if (!(scale2 > 0) || !std::isfinite(scale2)) return false;
  // Depressed cubic x^3 + p x + q, lambda = x - c2 / 3.
  const double shift = c2 / 3.0;
  const double p = c1 - c2 * shift;
  const double q = 2.0 * shift * shift * shift - shift * c1 + c0;
  double roots[3];
  int count = 0;
  const double disc = 0.25 * q * q + p * p * p / 27.0;
  if (disc > 0) {
    const double sq = std::sqrt(disc);
    roots[count++] = std::cbrt(-0.5 * q + sq) + std::cbrt(-0.5 * q - sq) - shift;
  } else if (p < 0) {
    const double m = 2.0 * std::sqrt(-p / 3.0);
    const double arg = std::clamp(3.0 * q / (p * m), -1.0, 1.0);
    const double phi = std::acos(arg) / 3.0;
    for (int k = 0; k < 3; ++k) {
      roots[count++] = m * std::cos(phi - 2.0 * std::numbers::pi * k / 3.0) - shift;
    }
  } else {
    return false;  // a triple root
  }
  double best_constraint = 0;
  bool found = false;
  for (int k = 0; k < count; ++k) {
    double lambda = roots[k];
    const double f = ((lambda + c2) * lambda + c1) * lambda + c0;
    const double df = (3.0 * lambda + 2.0 * c2) * lambda + c1;
    if (df != 0) lambda -= f / df;
    const Eigen::Matrix3d a = r - lambda * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d x01 = a.row(0).transpose().cross(a.row(1).transpose());
    const Eigen::Vector3d x02 = a.row(0).transpose().cross(a.row(2).transpose());
    const Eigen::Vector3d x12 = a.row(1).transpose().cross(a.row(2).transpose());
    const double n01 = x01.squaredNorm(), n02 = x02.squaredNorm(), n12 = x12.squaredNorm();
    const Eigen::Vector3d& v = n01 >= n02 && n01 >= n12 ? x01 : (n02 >= n12 ? x02 : x12);
    const double a2 = a.squaredNorm();
    if (!(v.squaredNorm() > 1e-16 * a2 * a2)) return false;  // repeated root: rank < 2
    const double constraint = Constraint(v);
    if (constraint > best_constraint) {
      best_constraint = constraint;
      out = v;
      found = true;
    }
  }
  return found;
}

// The reduced eigenproblem of Halir & Flusser on the scatter blocks of centred points with
// unit RMS radius (n points, mean (mx, my), scale `scale` in pixels); the ellipse is mapped
// back to pixels.
bool SolveScatter(const Eigen::Matrix3d& s1, const Eigen::Matrix3d& s2, const Eigen::Matrix3d& s3,
                  double n, double mx, double my, double scale, Ellipse& out) {
  const double inv_n = 1.0 / n;
  // Collinear points make S3 singular (x, y and 1 linearly dependent). In centred, unit-RMS
  // coordinates its top-left block over n is the covariance, with trace 1.
  const double cov_det = (s3(0, 0) * s3(1, 1) - s3(0, 1) * s3(0, 1)) * inv_n * inv_n;
  if (!(cov_det > kMinScatterDeterminant)) return false;

  // The linear part a2 = T a1 minimises the algebraic distance for a given quadratic part a1
  // (section 3, eq. 18), leaving the reduced scatter M = S1 + S2 T (a Schur complement).
  const Eigen::Matrix3d t = -s3.inverse() * s2.transpose();
  const Eigen::Matrix3d m = s1 + s2 * t;
  // Premultiply by C1^-1, C1 = [0 0 2; 0 -1 0; 2 0 0] (the constraint 4ac - b^2): rows
  // (M_2 / 2, -M_1, M_0 / 2) (eq. 28).
  Eigen::Matrix3d reduced;
  reduced.row(0) = 0.5 * m.row(2);
  reduced.row(1) = -m.row(1);
  reduced.row(2) = 0.5 * m.row(0);

  // Of the three eigenvectors, exactly one satisfies the constraint a1^T C1 a1 = 4ac - b^2 > 0
  // (Fitzgibbon et al., section 3; it belongs to the only non-negative eigenvalue). Take the
  // one with the largest constraint value after unit normalisation, robust to an eigenvalue
  // that rounding pushes slightly negative on exact data.
  Eigen::Vector3d a1;
  if (!ClosedFormEigenvector(reduced, a1)) {
    const Eigen::EigenSolver<Eigen::Matrix3d> solver(reduced, /*computeEigenvectors=*/true);
    if (solver.info() != Eigen::Success) return false;
    const Eigen::Matrix3cd vectors = solver.eigenvectors();
    int best = -1;
    double best_constraint = 0;
    for (int k = 0; k < 3; ++k) {
      // The eigenvalues are real in theory; a complex pair (from a 2x2 Schur block) is
      // rounding between two negative ones and cannot be the solution.
      if (solver.eigenvalues()(k).imag() != 0) continue;
      const Eigen::Vector3d v = vectors.col(k).real();
      const double constraint = Constraint(v);
      if (constraint > best_constraint) {
        best_constraint = constraint;
        best = k;
      }
    }
    if (best < 0) return false;
    a1 = vectors.col(best).real();
  }
  const Eigen::Vector3d a2 = t * a1;

  Ellipse unit;
  if (!ConicToEllipse({a1(0), a1(1), a1(2), a2(0), a2(1), a2(2)}, unit)) return false;
  Ellipse e;
  e.cx = mx + scale * unit.cx;
  e.cy = my + scale * unit.cy;
  e.a = scale * unit.a;
  e.b = scale * unit.b;
  e.angle = unit.angle;
  out = e;
  return true;
}

}  // namespace

bool FitEllipseDirect(std::span<const float> xs, std::span<const float> ys, Ellipse& out) {
  GESTALT_CHECK(xs.size() == ys.size());
  const std::size_t n = xs.size();
  if (n < 5) return false;

  // Conditioning (Halir & Flusser, section 4 remarks on scaling): the monomials up to x^2 of
  // pixel coordinates span many orders of magnitude, so fit in coordinates with zero mean and
  // unit RMS distance from the mean. A similarity transform maps ellipses to ellipses, so the
  // fitted ellipse is mapped back geometrically (centre shifted and scaled, axes scaled,
  // angle unchanged), which is the de-normalised conic's ellipse without re-expanding it.
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += xs[i];
    my += ys[i];
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  mx *= inv_n;
  my *= inv_n;
  double r2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = xs[i] - mx, dy = ys[i] - my;
    r2 += dx * dx + dy * dy;
  }
  if (!(r2 > 0) || !std::isfinite(r2)) return false;  // coincident points (or not finite)
  const double scale = std::sqrt(r2 * inv_n);
  const double inv_scale = 1.0 / scale;

  // Scatter blocks (Halir & Flusser, section 3): with D1 = [x^2 xy y^2] and D2 = [x y 1],
  // S1 = D1^T D1, S2 = D1^T D2, S3 = D2^T D2. Only the upper triangles of S1 and S3 are
  // accumulated; they are symmetric.
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s3 = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (xs[i] - mx) * inv_scale;
    const double y = (ys[i] - my) * inv_scale;
    const Eigen::Vector3d d1(x * x, x * y, y * y);
    const Eigen::Vector3d d2(x, y, 1.0);
    s1.triangularView<Eigen::Upper>() += d1 * d1.transpose();
    s2 += d1 * d2.transpose();
    s3.triangularView<Eigen::Upper>() += d2 * d2.transpose();
  }
  s1.triangularView<Eigen::StrictlyLower>() = s1.transpose();
  s3.triangularView<Eigen::StrictlyLower>() = s3.transpose();

  return SolveScatter(s1, s2, s3, static_cast<double>(n), mx, my, scale, out);
}

void ConicMoments::Add(const MomentFrame& frame, double px, double py) {
  const double x = (px - frame.origin_x) * frame.inv_scale;
  const double y = (py - frame.origin_y) * frame.inv_scale;
  double xp[5] = {1, x, x * x, x * x * x, x * x * x * x};
  double yp[5] = {1, y, y * y, y * y * y, y * y * y * y};
  for (int d = 0; d <= 4; ++d) {
    for (int q = 0; q <= d; ++q) m[static_cast<std::size_t>(Index(d - q, q))] += xp[d - q] * yp[q];
  }
}

bool FitEllipseMoments(const ConicMoments& moments, const MomentFrame& frame, Ellipse& out) {
  const double n = moments.count();
  if (!(n >= 5) || !(frame.inv_scale > 0)) return false;
  const auto raw = [&](int p, int q) {
    return moments.m[static_cast<std::size_t>(ConicMoments::Index(p, q))];
  };
  const double ax = raw(1, 0) / n, ay = raw(0, 1) / n;  // mean, frame coordinates
  // Centred moments by the binomial expansion of (x - ax)^p (y - ay)^q.
  static constexpr double kBinom[5][5] = {
      {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
  double pax[5] = {1, -ax, ax * ax, -ax * ax * ax, ax * ax * ax * ax};
  double pay[5] = {1, -ay, ay * ay, -ay * ay * ay, ay * ay * ay * ay};
  double mu[5][5] = {};
  for (int p = 0; p <= 4; ++p) {
    for (int q = 0; p + q <= 4; ++q) {
      double sum = 0;
      for (int i = 0; i <= p; ++i) {
        for (int j = 0; j <= q; ++j)
          sum += kBinom[p][i] * kBinom[q][j] * pax[p - i] * pay[q - j] * raw(i, j);
      }
      mu[p][q] = sum;
    }
  }
  const double r2 = (mu[2][0] + mu[0][2]) / n;
  if (!(r2 > 0) || !std::isfinite(r2)) return false;
  const double unit = 1.0 / std::sqrt(r2);  // frame units -> unit RMS radius
  double us[5] = {1, unit, unit * unit, unit * unit * unit, unit * unit * unit * unit};
  const auto c = [&](int p, int q) { return mu[p][q] * us[p + q]; };
  Eigen::Matrix3d s1, s2, s3;
  s1 << c(4, 0), c(3, 1), c(2, 2), c(3, 1), c(2, 2), c(1, 3), c(2, 2), c(1, 3), c(0, 4);
  s2 << c(3, 0), c(2, 1), c(2, 0), c(2, 1), c(1, 2), c(1, 1), c(1, 2), c(0, 3), c(0, 2);
  s3 << c(2, 0), c(1, 1), c(1, 0), c(1, 1), c(0, 2), c(0, 1), c(1, 0), c(0, 1), c(0, 0);
  const double to_px = 1.0 / frame.inv_scale;
  return SolveScatter(s1, s2, s3, n, frame.origin_x + ax * to_px, frame.origin_y + ay * to_px,
                      to_px / unit, out);
}

}  // namespace gestalt
