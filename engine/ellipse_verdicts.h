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
// The arcs' laxer partial cap candidates are confirmed the same way only when edgels support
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
#include "engine/line_grouping.h"
#include "engine/status.h"

namespace gestalt {

struct EllipseVerdictOptions {
  bool silhouettes = true;  // reported ellipses that are a cylinder's silhouette are dropped
  // The literature's match criterion for ellipses (overlap of the filled shapes, as
  // shared/eval/evaluate_ellipses.py scores): the ellipse is the outline, and not a cap.
  double silhouette_overlap = 0.8;
  bool strip_caps = true;  // strips that a one-cap cylinder stands on are reported
  // ... and the arcs' cap candidates supported along this share of their perimeter (above 1:
  // none). EllipseOptions::min_support's default, the stage's bound for a whole ellipse.
  double min_arc_cap_support = 0.75;
  Status Validate() const;
};

enum class EllipseVerdict : uint8_t {
  kReported = 0,      // reported by the ellipse stage, and not a silhouette
  kSilhouette = 1,    // reported by the stage, but a cylinder's outline: not reported
  kCandidate = 2,     // a cap candidate that nothing confirmed: not reported
  kConfirmedCap = 3,  // a cap candidate that a one-cap cylinder confirms: reported
};
const char* EllipseVerdictName(EllipseVerdict v);  // "reported", "silhouette", ...
inline bool IsReported(EllipseVerdict v) {
  return v == EllipseVerdict::kReported || v == EllipseVerdict::kConfirmedCap;
}

// One verdict per ellipse the grouper registered (index e as in LineGrouper::ellipse(e)), and
// for kSilhouette and kConfirmedCap the cylinder behind it (the strongest, if several), else
// an invalid id. Reuses the vectors' room.
struct EllipseVerdicts {
  std::vector<EllipseVerdict> verdict;
  std::vector<CylinderId> by;
  std::vector<uint32_t> order;  // scratch: the unmasked cylinders, strongest first
};
// `store` (optional): the frame's EllipseStore, for the cap candidates' support; without it
// only strips are confirmed.
void JudgeEllipses(const LineGrouper& grouper, const CylinderStore& cylinders,
                   const EllipseVerdictOptions& options, EllipseVerdicts& out,
                   const EllipseStore* store = nullptr);

// The overlap (area of intersection over area of union) of two filled ellipses, each taken
// as its inscribed polygon of 64 vertices (area within 0.2 %).
double EllipseOverlap(const Ellipse& a, const Ellipse& b);

}  // namespace gestalt
