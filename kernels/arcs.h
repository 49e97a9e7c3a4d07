// Arc kernels: circles through three points, algebraic circle fits, and the cutting of an
// ordered edgel chain into circular arcs by RANSAC. Stateless and re-entrant; no heap
// allocation (the recursion keeps its pending ranges on a fixed-size stack).
//
// Reference: vs3-algorithms.md section 2.4 (FitArcRANSAC: 10 trials per range, circle through
// edgels i, (i+k)/2 and k, every edgel in between within 1 px, extended outward while the
// edgels stay within 1 px, recursion on the parts left and right of the best arc). We differ:
// - the random generator is a SplitMix64 stream seeded per chain by the caller, so the arcs
//   of a chain do not depend on which thread cuts them or on the chains before it;
// - the best trial is refitted by least squares (Kasa) to all its edgels and extended again,
//   which centres the circle on the whole arc instead of three of its edgels;
// - a piece that is straight within the line tolerance (its sagitta, the largest distance of
//   the arc from its chord, is below min_sagitta_px) is no arc: a straight edge fits circles
//   of any large radius, and such "arcs" would only feed the grouping with lines.
#pragma once

#include <cstdint>
#include <span>

namespace gestalt {

struct ArcFitOptions {
  // Largest distance (px) of an edgel from the circle (reference 2.4: 1 px).
  float tolerance_px = 1.0f;
  // Fewest edgels of an arc (reference 2.4: 6).
  int min_edgels = 6;
  // RANSAC trials per range. The reference makes 10; with sub-pixel edgels a trial costs a
  // few hundred nanoseconds, and more trials find the longest arc of a long chain more often.
  int trials = 16;
  // Radius bounds, px (reference: 2 < r < 1e7, "FormArcs::MIN_RADIUS"). The upper bound is
  // moot with the sagitta test below; it only keeps the arithmetic finite.
  float min_radius_px = 2.0f;
  float max_radius_px = 1e5f;
  // A piece whose sagitta is below this (px) is straight: the line splitter's tolerance
  // (kernels/lines.h split_tolerance_px) would have kept it as one line.
  float min_sagitta_px = 1.0f;
};

struct Circle {
  double cx = 0, cy = 0, r = 0;
};

// The circle through three points; false when they are (nearly) collinear.
bool CircleThrough(double x1, double y1, double x2, double y2, double x3, double y3, Circle& out);

// Least-squares circle (Kasa: minimises sum (|p - c|^2 - r^2)^2) through the points, computed
// in coordinates centred on their mean. False for fewer than 3 points or collinear points.
bool FitCircleKasa(std::span<const float> xs, std::span<const float> ys, Circle& out);

// Cuts the chain (xs[i], ys[i]), i in [0, n), into arcs. After the call, for every arc
// [first, last] found: marks[first] |= kArcFirst and marks[last] |= kArcLast. Arcs do not
// overlap and have at least options.min_edgels edgels, so one edgel is never both (marks must
// be zero on entry). `seed` fixes the random trials. Returns the number of arcs.
inline constexpr uint8_t kArcFirst = 1;
inline constexpr uint8_t kArcLast = 2;
int CutArcs(std::span<const float> xs, std::span<const float> ys, const ArcFitOptions& options,
            uint64_t seed, std::span<uint8_t> marks);

// The signed angle (radians, positive from +x toward +y) that the edgels [i, k] sweep around
// circle `c`, in edgel order: summed over the edgels at eighths of the range, so that each
// step is well under half a turn and its sign is unambiguous even on a closed circle.
double SweptAngle(const Circle& c, std::span<const float> xs, std::span<const float> ys, uint32_t i,
                  uint32_t k);

// Sagitta (px) of the arc of circle `c` from (x1, y1) through (xm, ym) to (x2, y2): the
// largest distance of the arc from its chord, r (1 - cos(span / 2)) for the angle `span` it
// sweeps (each of the two steps taken the shorter way round, so (xm, ym) should be near the
// middle of the arc). At a full turn the middle point is half a turn from both ends and the
// sign of each step is a matter of rounding: CutArcs measures the swept angle over eighths of
// the arc instead (SweptAngle).
double ArcSagitta(const Circle& c, double x1, double y1, double x2, double y2, double xm,
                  double ym);

}  // namespace gestalt
