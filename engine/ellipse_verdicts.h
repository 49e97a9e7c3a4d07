// Ellipse verdicts: which of a frame's ellipses are reported as images of circles once the
// cylinders have run. The ellipse stage (engine/ellipses.h) judges an ellipse by its edgels
// alone; two things it cannot tell are settled one level up, by the cylinders:
//  - A short lying cylinder's whole silhouette (two half caps joined by short sides) fits an
//    ellipse within half a pixel, and the stage reports it. It is no circle's image. When an
//    unmasked cylinder's outline (the hull of its two caps) overlaps a reported ellipse by
//    `silhouette_overlap` (IoU) or more, and neither of its caps does, the ellipse is that
//    cylinder's silhouette and is not reported.
//  - The flat top of a standing cylinder seen from a low camera is a strip a few pixels high:
//    its two rims give two lines, not arcs, and the stage proposes the ellipse between them
//    only as a cap candidate, since a box's thin top face is the same strip with the same
//    support (docs/RESULTS.md, "Flat caps from pairs of lines"). A one-cap cylinder on such a
//    strip -- sides at both vertices, the far rim on the edge map, the body shaded across its
//    axis and not along it -- tells the two apart: the strip is reported as a cap.
//  - Below `min_axis_ratio` (and `flat_max_minor_px`) a reported ellipse is a cap candidate
//    too, confirmed the same way (by a one-cap cylinder whose body is shaded as a strip's).
//  - An ellipse whose interior is shaded like a curved body's (a sphere's or a torus's
//    outline) is not reported unless an unmasked cylinder holds it as a cap.
//  - Of two reported ellipses that overlap by `duplicate_overlap` or more (the two edges of a
//    thick rim, which the stage keeps apart), only the stronger is reported.
// The arcs' laxer partial cap candidates are confirmed the same way (and by a two-cap cylinder
// on either of its caps: `two_cap_caps`) only when edgels support
// them as a whole ellipse's are (min_arc_cap_support, the stage's EllipseOptions::min_support)
// and they lack only the arcs' coverage: most are fitted to 35 % of a rim, and a cylinder on
// one confirms that a cap is there, not the fit's shape (on playground-seq at 50 ms, 2 of 10
// such caps overlap their labels by 0.8, against 42 of the 43 confirmed strips at 35000
// cycles; the 2 are the ones supported along 0.93 and 0.99 of their perimeter: docs/RESULTS.md,
// "Ellipses confirmed by cylinders").
//
// A function of the tree's state, so it holds at every moment of the anytime loop: more
// cylinders, more verdicts. Cheap (a polygon overlap per reported ellipse and cylinder), and
// computed on demand, not per growth step.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/cylinders.h"
#include "engine/ellipses.h"
#include "engine/line_grouping.h"
#include "engine/status.h"

namespace gestalt {

// EllipseVerdictOptions::max_interior_shading at this value turns the shading test off.
inline constexpr double kShadingOff = 1e12;

struct EllipseVerdictOptions {
  bool silhouettes = true;  // reported ellipses that are a cylinder's silhouette are dropped
  // The literature's match criterion for ellipses (overlap of the filled shapes, as
  // shared/eval/evaluate_ellipses.py scores): the ellipse is the outline, and not a cap.
  double silhouette_overlap = 0.8;
  bool strip_caps = true;  // strips that a one-cap cylinder stands on are reported
  // ... and the arcs' cap candidates supported along this share of their perimeter (above 1:
  // none). EllipseOptions::min_support's default, the stage's bound for a whole ellipse.
  double min_arc_cap_support = 0.75;
  // ... by two-cap cylinders too (either cap), the arcs' candidates only: two rims joined by
  // sides are stronger evidence than one, but a strip over a box's front face is joined to its
  // bottom edge by the same sides, and only the one-cap cylinders' body-shading test tells a
  // strip's body apart (a strip, or a reported ellipse too flat for min_axis_ratio, stays the
  // one-cap cylinders' to confirm; an arcs' candidate is confirmed on its support alone, as
  // under a one-cap cylinder). On
  // the synthetic sets most are the caps of lying cylinders; docs/RESULTS.md, "Ellipses
  // confirmed by cylinders".
  bool two_cap_caps = true;
  // Reported ellipses flatter than this (minor over major axis) become cap candidates, which
  // only a one-cap cylinder confirms, as for the strips. 0.2 is the flattest ellipse the stage
  // is asked to find alone (issue 5); below it the two rims are nearly parallel lines a few
  // pixels apart, which any thin elongated blob gives as well -- a shadow's edge, a box's
  // thin top face (docs/RESULTS.md, "Flat and shaded ellipses"). 0 turns it off.
  double min_axis_ratio = 0.2;
  // ... and whose minor semi-axis is under this (px): the rims within 8 px of each other. The
  // true flat caps of the synthetic sets reach b/a 0.15-0.18 at minor semi-axes of 4.9-9 px,
  // the false ones 2-3.4 px (docs/RESULTS.md, "Flat and shaded ellipses").
  double flat_max_minor_px = 4;
  // Reported ellipses that no unmasked cylinder holds as a cap, with an interior shaded like
  // a curved body's: the smooth part of the brightness inside (InteriorShading) over the
  // rim's contrast above this (kShadingOff: off, nothing measured). A flat face is lit evenly up to
  // its texture, so the smooth part is small beside the rim's step; a sphere's or a torus's outline
  // holds a shading ramp over its whole range. Measured in docs/RESULTS.md ("Flat and shaded
  // ellipses").
  double max_interior_shading = 0.5;
  // A reported ellipse that overlaps a stronger reported one (earlier in the grouper's order:
  // the stage's rank, then the confirmed caps) by this (IoU) or more is the same ellipse found
  // twice -- the two edges of a thick rim, a cap fitted from two groups -- and is not reported.
  // 0.6 is the least overlap of two ellipses that could both match one true ellipse under the
  // literature's 0.8 criterion: 1 - IoU is a distance (the Jaccard distance), so two ellipses
  // each within 0.2 of a third are within 0.4 of each other. Above 1: off.
  double duplicate_overlap = 0.6;
  Status Validate() const;
};

enum class EllipseVerdict : uint8_t {
  kReported = 0,      // reported by the ellipse stage, and not a silhouette
  kSilhouette = 1,    // reported by the stage, but a cylinder's outline: not reported
  kCandidate = 2,     // a cap candidate that nothing confirmed: not reported
  kConfirmedCap = 3,  // a cap candidate that a one-cap cylinder confirms: reported
  kFlat = 4,          // reported by the stage, too flat (min_axis_ratio), not confirmed
  kShaded = 5,        // reported by the stage, a curved body's outline (max_interior_shading)
  kDuplicate = 6,     // would be reported, but a stronger reported ellipse is the same one
};
const char* EllipseVerdictName(EllipseVerdict v);  // "reported", "silhouette", ...
inline bool IsReported(EllipseVerdict v) {
  return v == EllipseVerdict::kReported || v == EllipseVerdict::kConfirmedCap;
}

// One verdict per ellipse the grouper registered (index e as in LineGrouper::ellipse(e)), and
// for kSilhouette and kConfirmedCap the cylinder behind it (the strongest, if several), else
// an invalid id. Reuses the vectors' room.
struct EllipseVerdicts {
  static constexpr uint32_t kNone = UINT32_MAX;
  std::vector<EllipseVerdict> verdict;
  std::vector<CylinderId> by;
  // For kDuplicate the reported ellipse (grouper index) it duplicates, else kNone.
  std::vector<uint32_t> duplicate_of;
  // InteriorShading of the ellipses that were measured (the reported ones no cylinder
  // holds), else -1.
  std::vector<float> shading;
  std::vector<uint8_t> held;    // scratch: an unmasked cylinder holds it as a cap
  std::vector<uint32_t> order;  // scratch: the unmasked cylinders, strongest first
  // Room for frames of up to `ellipses` registered ellipses and `cylinders` cylinders, so
  // that judging them allocates nothing.
  void Reserve(uint32_t ellipses, uint32_t cylinders) {
    verdict.reserve(ellipses);
    by.reserve(ellipses);
    duplicate_of.reserve(ellipses);
    shading.reserve(ellipses);
    held.reserve(ellipses);
    order.reserve(cylinders);
  }
};
// `store` (optional): the frame's EllipseStore, for the cap candidates' support; without it
// only strips are confirmed. `gradient` (optional): the frame's gradient, for the shading
// test; without it no ellipse is found shaded. `min_body_shading`: a flat ellipse is
// confirmed only by a cylinder whose body is shaded across its axis by this much
// (CylinderOptions::min_body_shading, which the cylinders ask of a strip's body: a flat
// ellipse is the same picture as a strip); a cylinder whose shading was not measured passes.
void JudgeEllipses(const LineGrouper& grouper, const CylinderStore& cylinders,
                   const EllipseVerdictOptions& options, EllipseVerdicts& out,
                   const EllipseStore* store = nullptr, const EdgeMapView& gradient = {},
                   double min_body_shading = 0);

// How a curved body's outline differs from a flat circle's: the brightness inside the ellipse
// (out to kShadingExtent of its size, clear of the rim) fitted by a quadratic through the
// gradient there (least squares; texture and noise average out, a shading ramp or dome does
// not), the fit's spread (standard deviation over the samples, grey levels) over the rim's
// contrast (the median over the rim of the strongest gradient within 2 px across it, as the
// step of grey levels that gives it). -1 when it cannot be measured: minor semi-axis under
// kShadingMinMinorPx, under 12 samples, or no contrast.
double InteriorShading(const EdgeMapView& gradient, const Ellipse& e);

// The overlap (area of intersection over area of union) of two filled ellipses, each taken
// as its inscribed polygon of 64 vertices (area within 0.2 %).
double EllipseOverlap(const Ellipse& a, const Ellipse& b);

}  // namespace gestalt
