#include "kernels/lines.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "kernels/check.h"

namespace gestalt {

void SplitChain(std::span<const float> x, std::span<const float> y, float tolerance_px,
                std::span<uint8_t> breaks) {
  const std::size_t n = x.size();
  GESTALT_CHECK(y.size() == n && breaks.size() == n);
  if (n == 0) return;
  std::fill(breaks.begin(), breaks.end(), uint8_t{0});
  breaks[0] = 1;
  breaks[n - 1] = 1;
  const float tol2 = tolerance_px * tolerance_px;
  // The pending right-hand intervals are implicit in `breaks`: after [first, last] is
  // accepted, the next interval runs from `last` to the next marked edgel.
  std::size_t first = 0;
  std::size_t last = n - 1;
  while (first < n - 1) {
    const float ax = x[first], ay = y[first];
    const float dx = x[last] - ax, dy = y[last] - ay;
    const float len2 = dx * dx + dy * dy;
    float worst = 0.0f;
    std::size_t worst_i = first;
    for (std::size_t i = first + 1; i < last; ++i) {
      const float px = x[i] - ax, py = y[i] - ay;
      // Squared distance from the chord (from the start point if the chord is degenerate,
      // as for a closed chain).
      const float cross = px * dy - py * dx;
      const float d2 = len2 > 1e-6f ? cross * cross / len2 : px * px + py * py;
      if (d2 > worst) {
        worst = d2;
        worst_i = i;
      }
    }
    if (worst > tol2) {
      breaks[worst_i] = 1;
      last = worst_i;
      continue;
    }
    first = last;
    last = first + 1;
    while (last < n - 1 && breaks[last] == 0) ++last;
  }
}

FittedLine FitLineTls(std::span<const float> x, std::span<const float> y) {
  const std::size_t n = x.size();
  GESTALT_CHECK(n >= 2 && y.size() == n);
  // Centre on the first edgel so the sums stay well conditioned in float-derived doubles.
  const double ox = x[0], oy = y[0];
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double px = x[i] - ox, py = y[i] - oy;
    sx += px;
    sy += py;
    sxx += px * px;
    sxy += px * py;
    syy += py * py;
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  const double mx = sx * inv_n, my = sy * inv_n;
  Eigen::Matrix2d cov;
  cov(0, 0) = sxx * inv_n - mx * mx;
  cov(0, 1) = cov(1, 0) = sxy * inv_n - mx * my;
  cov(1, 1) = syy * inv_n - my * my;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
  eig.computeDirect(cov);
  // Eigenvalues ascending: the largest one's vector is the line direction; the smallest
  // eigenvalue is the mean squared distance from the line.
  Eigen::Vector2d dir = eig.eigenvectors().col(1);
  const Eigen::Vector2d chord(x[n - 1] - x[0], y[n - 1] - y[0]);
  if (dir.dot(chord) < 0) dir = -dir;
  const Eigen::Vector2d c(mx + ox, my + oy);
  const double t1 = dir.dot(Eigen::Vector2d(x[0] - c.x(), y[0] - c.y()));
  const double t2 = dir.dot(Eigen::Vector2d(x[n - 1] - c.x(), y[n - 1] - c.y()));
  FittedLine line;
  line.x1 = static_cast<float>(c.x() + t1 * dir.x());
  line.y1 = static_cast<float>(c.y() + t1 * dir.y());
  line.x2 = static_cast<float>(c.x() + t2 * dir.x());
  line.y2 = static_cast<float>(c.y() + t2 * dir.y());
  line.rms = static_cast<float>(std::sqrt(std::max(0.0, eig.eigenvalues()(0))));
  return line;
}

}  // namespace gestalt
