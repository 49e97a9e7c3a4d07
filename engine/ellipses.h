// Ellipses from arcs: arc junctions, greedy convex arc groups, direct least-squares ellipse
// fits, support and angular coverage, ranking and masking. One frame, one thread.
//
// Reference: vs3-algorithms.md sections 2.5 (arc junctions END -> START, greedy growth from
// every arc in rank order, convexity) and 2.6 (fit to all edgels of the group, support within
// 1 px, masking by shared arcs); Zillich & Matas 2003. We differ, each for a reason given at
// the option or in ellipses.cc:
// - junctions are found through a grid of arc start points instead of tangent search lines in
//   a vote image (the arcs are all known at once, so nothing is gained by growing lines);
// - a group grows only while the ellipse fitted to all its arcs passes within
//   group_tolerance_px of sample edgels of every arc: this is the reference's "ELL" criterion,
//   cheap here because each arc carries the conic moments of its edgels (one 3x3
//   eigenproblem per tested extension, whatever the edgel count);
// - support is measured on the edge map, not only on the group's own arcs: the fraction of the
//   perimeter, sampled every pixel, with an edge pixel within support_tolerance_px whose
//   gradient is normal to the ellipse;
// - an ellipse is masked by a better one that shares an arc or that is nearly the same ellipse;
// - a ring drawn with a thin line is refitted to the middle of its two edges (stroke_centres);
// - beside the reported ellipses, laxer cap candidates for the cylinder formers alone (see
//   EllipseOptions::cap_partial).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/arcs.h"
#include "engine/ids.h"
#include "engine/lines.h"
#include "engine/segments.h"
#include "kernels/conic_fit.h"

namespace gestalt {

struct EllipseOptions {
  // Arc junctions. The end of arc a links to the start of arc b when the gap between them is
  // at most min(radius, arc length) of the longer-reaching arc (the reference's tangent
  // search-line length), clamped to [min_link_gap_px, max_link_gap_px].
  float min_link_gap_px = 4.0f;   // two edge pixels missing at a junction of edges
  float max_link_gap_px = 48.0f;  // bounds the grid search; caps seen at VGA are < 100 px
  // The tangent turns from a's end to b's start by at least -max_link_backturn (noise on a
  // nearly straight junction) and at most max_link_turn (radians).
  float max_link_backturn = 0.35f;  // 20 degrees
  float max_link_turn = 3.1f;       // a gap across a vertex of a flat ellipse turns up to pi
  // Junctions kept per arc end, best (smallest gap relative to reach) first. An arc end in
  // texture meets dozens of starts; a growth step tries at most 2 x this many fits.
  int links_per_end = 4;
  // Greedy growth: every arc of a group lies within this (px) of the group's ellipse, tested
  // on five edgels per arc (first, quarter, middle, three quarters, last). A little above the
  // arcs' own 1 px (reference 2.4), since an arc's ends bend away from its circle on an
  // ellipse: 1.5 px gave lower precision on every scored set, 1 px stopped groups of the flat
  // 2-px outlines of tests/engine/ellipses_test.cc short of their whole ring
  // (docs/RESULTS.md, "Ellipses").
  float group_tolerance_px = 1.25f;
  // Bounds one growth; the true ellipses found on the scored sets had 1 to 4 arcs.
  int max_group_arcs = 24;
  // Validation. Reference 2.6 rejects b <= 2 px (FormArcs::MIN_RADIUS); the flat caps of
  // standing cylinders seen from a low camera have b down to 1.7 px.
  float min_semi_minor_px = 1.5f;
  // Smaller ellipses are rejected: below a perimeter of 45 px (a circle of radius 7 px) an
  // ellipse is a handful of 6-edgel arcs, and blobs and texture fit them. With a 30 px
  // minimum, 2 true and 105 false ellipses had perimeters in [30, 45) on the rendered sets and
  // the Prasad photos (bench/ellipse_breakdown.py; docs/RESULTS.md, "Ellipses").
  float min_perimeter_px = 45.0f;
  // Flatter ellipses are rejected; the flattest cap we must find has b / a = 0.2.
  float min_axis_ratio = 0.12f;
  // Acceptance. An ellipse needs both its own arcs to cover min_coverage of it (parametric
  // angle) and edge support (see above) along min_support of its perimeter. Half-hidden
  // ellipses pass the weaker partial test: coverage and support of at least min_partial, over
  // at least min_partial_supported_px of perimeter -- a long curve that stays within a pixel
  // of one ellipse is rarely an accident, a short one often is. With a support minimum of 0.5,
  // true ellipses on playground-seq had a median support of 0.92 and false ones 0.69
  // (bench/ellipse_breakdown.py); the values taken are ablated in docs/RESULTS.md, "Ellipses".
  float min_coverage = 0.6f;
  float min_support = 0.75f;
  float min_partial = 0.45f;
  float min_partial_supported_px = 100.0f;
  // An ellipse supported on the edge map along edge_confirmed_support of its perimeter, over
  // at least min_partial_supported_px, is whole when its arcs cover edge_confirmed_coverage
  // of it (min_coverage's job, that the fit is not extrapolated from a short curve, is done by
  // the edges). A rim's edge that is cut into pieces, by a pole in front of a round sign or by
  // texture across a cap, gives arcs on only part of it. The support is min_support's, what a
  // whole ellipse needs anyway; the coverage cap_partial's, the least any ellipse here needs.
  // 0.8 and 0.85 gave the same except on the smartphone set, whose sign crossed by its pole
  // (support 0.77) only 0.75 finds (docs/RESULTS.md, "Rims on the edge map"). Above 1: off.
  float edge_confirmed_support = 0.75f;
  float edge_confirmed_coverage = 0.35f;
  // Cap candidates: an ellipse that fails the tests above but passes the partial test with
  // these laxer bounds is kept for the cylinder formers alone -- not reported, not used by the
  // cones or the cubes -- and masked after every reported one (so the reported ellipses are
  // exactly those without it). A lying cylinder's near cap shows the outer rim (its
  // silhouette, about 0.6 of it) and a faint inner rim; on a small drum that is 45 px of
  // edge, below min_partial_supported_px. The ablation in docs/RESULTS.md ("Cylinders and
  // cones") measured 0.35 and 60 px on all ellipses; 0 turns cap candidates off. When the
  // grown group fails every test, its seed arc alone is tried as a cap candidate: greedy
  // growth may take in a neighbouring rim that passes group_tolerance_px but spoils the fit.
  float cap_partial = 0.35f;
  float cap_partial_supported_px = 40.0f;
  bool cap_seed_retry = true;  // the seed-arc retry above (35000 cycles: 196 -> 199 cylinders)
  // Flat caps from pairs of lines ("strips"). The top of a standing cylinder seen from a low
  // camera is a strip 3-7 px high: its two rims curve too little for arcs (their sagitta over
  // the part that the edge linker keeps is below ArcFitOptions::min_sagitta_px), but the line
  // splitter fits each rim with a line. Two lines, each at least strip_min_line_px long,
  // parallel within strip_max_angle, strip_min_width_px to strip_max_width_px apart (the
  // distance of the second line's middle from the first line's direction: 2b) and overlapping
  // along their direction by strip_min_overlap of the shorter, propose the ellipse between
  // them: centre halfway, b half the distance, major axis along their mean direction, a from
  // their joint extent (EllipseFinder::Run). It is validated as a group's ellipse is (the two
  // lines' edgels for coverage and RMS, support on the edge map), except for
  // min_perimeter_px (the two lines are the evidence that rule asks for, and the flattest
  // caps, a = 9 px and b = 1.7 px, have a perimeter of 41 px) and the coverage (see
  // EllipseFinder::Run). A long thin bar gives no strip: its ellipse is flatter than
  // min_axis_ratio.
  // On, as cap candidates only (strips_reported off). At this scale a box's thin top face is
  // the same strip, with the same support: on playground-seq, reported strips raise the
  // ellipses' recall from 0.56 to 0.84 but precision falls from 0.66 to 0.18. As cap
  // candidates, a cylinder on a strip needs a body shaded across its axis and not along it
  // (CylinderOptions::min_body_shading, max_shading_along): then they add 39 true and 5 false
  // cylinders on playground-seq at 35000 cycles, and 18 false ones on the HOPE photos
  // (docs/RESULTS.md, "Flat caps from pairs of lines").
  bool strips = true;
  bool strips_reported = false;     // strips are reported ellipses, not only cap candidates
  float strip_max_angle = 0.1f;     // radians (5.7 degrees): the two halves of a rim are mirror
                                    // images, so their chords are parallel up to edgel noise
  float strip_min_width_px = 3.0f;  // 2 x min_semi_minor_px
  // Caps with b >= 3 px curve enough for arcs: 75 of 79 of them on playground-seq were found
  // by the arc groups alone (docs/RESULTS.md, "Ellipses"); 7 px leaves a margin.
  float strip_max_width_px = 7.0f;
  float strip_min_overlap = 0.7f;  // of the shorter line; the rims of one cap overlap wholly
  float strip_min_line_px = 8.0f;  // a cap of the smallest perimeter has rims of ~15 px
  // A strip is a cap candidate with this many supported pixels (in place of
  // cap_partial_supported_px): its two lines, paired as parallel, overlapping rims, are more
  // structure than arcs bring, and a strip is small by construction -- the top of
  // playground-seq's standing cylinder (a = 9-10 px, b = 2-2.5 px) has a perimeter of about
  // 42 px, of which 30-38 are supported, under the arcs' 40. Lowering the bound for all cap
  // candidates instead (30 px) added 36 false cylinders on the HOPE photos, mostly two arc
  // caps (docs/RESULTS.md).
  float strip_cap_supported_px = 30.0f;
  // Largest root mean square distance of the group's edgels from its ellipse, in units of the
  // frame's edgel noise (LowLevelSummary::edgel_noise_px), taken as at least min_noise_px.
  float max_rms_noise = 2.5f;
  float min_noise_px = 0.05f;
  float support_tolerance_px = 1.0f;  // issue 5: "covered by edgels within 1 px"
  float support_max_angle = 0.4f;     // radians (23 degrees) between gradient and normal
  // Two ellipses are the same when their centres, semi-major and semi-minor axes all differ
  // by at most this fraction of the semi-minor axis of the smaller one: fits of one rim from
  // different groups differ by a pixel or so, the two edges of a rim or a ring by more.
  float duplicate_fraction = 0.15f;
  // Thin strokes: a ring drawn with a line (a glyph's loop, a painted circle) has two edges of
  // opposite polarity, and its arcs may come from either, so the group's fit mixes the two
  // (a from the outer edge, b from the inner one). When an opposite-polarity edge of a similar
  // step runs beside the ellipse's own, 2 px to stroke_max_width_px (and at most
  // stroke_max_width_fraction of b) away, along stroke_min_share of its perimeter, the
  // ellipse becomes the one fitted to the midpoints: the stroke's centre line, which is where
  // the ring is (the Prasad labels put thin rings there too). Support and rank stay the edge's;
  // cap candidates are refitted too. A wider band is two edges, each its own ellipse.
  bool stroke_centres = true;
  // The glyph strokes of Prasad's 027_0003 are 2-3 px wide at their loops; 4 px leaves a pixel
  // of margin (not tuned).
  float stroke_max_width_px = 4.0f;
  // A flat cap's two rims are 2b apart across its middle, over 0.75 b. Toward its vertices the
  // chord along the normal shortens (to about 0.6 b at b / a = 0.12); there what keeps the
  // rims from pairing is the support angle, which the other rim's gradient fails. At 0.5 b, a
  // 3-px glyph loop of b = 5.9 px on Prasad's 027_0003 stayed a mixed fit.
  float stroke_max_width_fraction = 0.75f;
  // Half the perimeter: a stroke along half a ring, the share at which the partial test
  // (min_partial, 0.45) trusts half an ellipse; the drawn rings of the tests pair along 0.9.
  float stroke_min_share = 0.5f;
};

// What the acceptance tests of EllipseOptions say of a fitted ellipse with this support, arc
// coverage and supported perimeter (px): a whole ellipse, a half-hidden one (partial), or a
// cap candidate (cap, for the cylinders alone; a strip needs strip_cap_supported_px).
struct EllipseAcceptance {
  bool whole = false, partial = false, cap = false;
};
EllipseAcceptance AcceptEllipse(float support, float coverage, int supported_px, bool strip,
                                const EllipseOptions& options);

// Read access to the frame's edge map: edge pixels, their gradient, and the grey image they
// came from (null where a caller has none: what reads it then does without).
struct EdgeMapView {
  int width = 0, height = 0;
  const uint8_t* state = nullptr;  // kernels/edges.h: == kEdgePixelState for an edge pixel
  const int16_t* gx = nullptr;     // the grey gradient
  const int16_t* gy = nullptr;
  const uint8_t* gray = nullptr;  // row-major, width x height
  // The gradient the edges came from: the grey one, or the colour one (EdgeOptions::colour).
  const int16_t* edge_gx = nullptr;
  const int16_t* edge_gy = nullptr;
};

class EllipseStore {
 public:
  void Clear();
  void Reserve(std::size_t ellipses, std::size_t arcs);
  EllipseId Append(const Ellipse& e, float support, float coverage, float score, float rms,
                   std::span<const ArcId> arcs);
  uint32_t Size() const { return static_cast<uint32_t>(ellipse_.size()); }

  const Ellipse& ellipse(EllipseId e) const { return ellipse_[e.value]; }
  float support(EllipseId e) const { return support_[e.value]; }
  float coverage(EllipseId e) const { return coverage_[e.value]; }
  float score(EllipseId e) const { return score_[e.value]; }
  // Root mean square distance (px) of the group's edgels from the ellipse.
  float rms(EllipseId e) const { return rms_[e.value]; }
  std::span<const ArcId> arcs(EllipseId e) const {
    return std::span<const ArcId>(arcs_).subspan(arc_begin_[e.value],
                                                 arc_begin_[e.value + 1] - arc_begin_[e.value]);
  }
  // A strip (EllipseOptions::strips): fitted between two lines, so it holds no arcs.
  bool strip(EllipseId e) const { return arcs(e).empty(); }
  // Invalid when the ellipse is reported; else the better ellipse that masks it.
  EllipseId masked_by(EllipseId e) const { return masked_by_[e.value]; }
  void set_masked_by(EllipseId e, EllipseId by) { masked_by_[e.value] = by; }
  // A cap candidate (EllipseOptions::cap_partial): for the cylinder formers only.
  bool cap_only(EllipseId e) const { return cap_only_[e.value] != 0; }
  void set_cap_only(EllipseId e, bool c) { cap_only_[e.value] = c ? 1 : 0; }
  // Unmasked and no cap candidate: an ellipse we report.
  bool reported(EllipseId e) const { return !masked_by(e).valid() && !cap_only(e); }

 private:
  std::vector<Ellipse> ellipse_;
  std::vector<float> support_, coverage_, score_, rms_;
  std::vector<EllipseId> masked_by_;
  std::vector<uint8_t> cap_only_;
  std::vector<uint32_t> arc_begin_{0};
  std::vector<ArcId> arcs_;
};

struct EllipseSummary {
  uint32_t arc_junctions = 0;
  uint32_t groups = 0;      // distinct groups grown (one per seed arc not yet explained)
  uint32_t candidates = 0;  // fitted and validated ellipses before masking
  uint32_t strips = 0;      // of which from pairs of lines (EllipseOptions::strips)
  uint32_t ellipses = 0;    // reported (unmasked, no cap candidates)
  uint32_t caps = 0;        // unmasked cap candidates
  float noise_px = 0;       // the edgel noise used (see EllipseOptions::max_rms_noise)
};

// The grouping and ellipse stage. Keeps every buffer between frames (no allocation once the
// buffers have grown to a frame's counts).
class EllipseFinder {
 public:
  void Reserve(std::size_t arcs);
  // Ellipses of `arcs` and, with EllipseOptions::strips, of pairs of `lines` into `out`
  // (ranked best first, masked ones included). `noise_px`: the frame's edgel noise (see
  // EllipseOptions::max_rms_noise); `line_tolerance_px`: the tolerance the lines were split
  // with (kernels/lines.h), which bounds how far along a flat rim a line reaches.
  void Run(const EdgeSegmentStore& segments, const ArcStore& arcs, const LineStore& lines,
           const EdgeMapView& edges, float noise_px, float line_tolerance_px,
           const EllipseOptions& options, EllipseStore& out);
  const EllipseSummary& summary() const { return summary_; }

 private:
  struct Link {
    uint32_t from, to;
    float cost;
  };
  void FindLinks(const ArcStore& arcs, const EdgeMapView& edges, const EllipseOptions& options);
  std::vector<uint32_t> cell_begin_, cell_arcs_;  // grid of arc start points (CSR)
  std::vector<Link> links_, in_links_;
  std::vector<uint32_t> out_begin_, in_begin_;  // CSR over links_ (by from) / in_links_ (by to)
  std::vector<uint32_t> order_;                 // arcs by rank
  std::vector<uint8_t> explained_;              // per arc: in a validated ellipse
  std::vector<ArcId> group_;
  struct Candidate {
    Ellipse e;
    float support, coverage, score, rms;
    uint32_t arc_begin, arc_count;
    bool cap_only;
    uint32_t line1, line2;  // a strip's two lines (kNoLine for an arc group's ellipse)
  };
  static constexpr uint32_t kNoLine = ~uint32_t{0};
  void FindStrips(const LineStore& lines, float line_tolerance_px, const EllipseOptions& options);
  struct StripLine {
    float mx, my;  // middle
    uint32_t line;
  };
  std::vector<StripLine> strip_lines_;  // lines that may be a rim, by mx
  struct StripProposal {
    Ellipse e;
    uint32_t line1, line2;
  };
  std::vector<StripProposal> strip_proposals_;
  std::vector<uint32_t> line_owner_;  // per line: the strip ellipse that owns it
  std::vector<Candidate> candidates_;
  std::vector<ArcId> candidate_arcs_;
  std::vector<uint32_t> rank_;
  std::vector<uint32_t> owner_;
  std::vector<float> noise_scratch_;  // per arc: the ellipse that owns it in the masking walk
  EllipseSummary summary_;
};

}  // namespace gestalt
