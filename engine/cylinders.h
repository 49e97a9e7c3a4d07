// Cylinders (reference vs3-algorithms.md 9.2): the caps are ellipses, the sides lines attached
// to the caps' vertices by E-junctions. Two ways, both on the arrival of a new E-junction:
//  1. Two caps (the reference): two extended ellipses share a side line -- a line, or a
//     collinearity chain, attached to one ellipse at one end and to the other at the other.
//     The reference's L1 code has no geometric check (quirk 6); we apply the L2 check: the
//     angle between the major axes, between the two side segments joining matching vertices,
//     and between each axis and each side's normal all at most max_angle, and each side's
//     length over each cap's diameter in [min_side_ratio, max_side_ratio]. Which vertices
//     match follows from the shared line.
//  2. One cap (ours): an ellipse whose two vertices hold side lines (chains) running the same
//     way, parallel and normal to its major axis (the same angle checks), of similar length
//     (min_side_balance) and ending a cap's width apart (min_far_cap_ratio; a cone's sides
//     meet). The far cap is not seen as an ellipse -- a cap facing away, or too flat, or half
//     hidden -- so it is predicted: the near cap moved along the longer side. Its half away
//     from the near cap, the cylinder's silhouette there, must be covered by edgels
//     (min_far_support). This is most of the lying cylinders and the standing ones whose
//     bottom rim is hidden by the body.
//  3. A short lying cylinder's silhouette (ours): when the sides are shorter
//     than the caps are wide (a drum, a tin on its side), the silhouette -- two half caps
//     joined by short sides -- is fitted as one ellipse S, elongated along the cylinder's
//     axis. S alone is an ellipse; what makes it a cylinder is the near cap's inner rim, the
//     half of the near cap that borders the body and lies inside S. The caps' axes follow
//     from S: semi-major A = S.b across the axis, semi-minor B along it, the centres at
//     +-(S.a - B) from S's centre on its major axis; B and the end that is near are the ones
//     whose inner rim is best covered by edgels (min_inner_support), over the rim's middle
//     (away from S, which it meets at the cap's vertices). Formed once per frame, when the
//     ellipses are registered (before growth: it needs no junction).
//  4. The same drum from its two rims (ours): where S is no ellipse the fit accepts (the
//     sides too long for it, or an arc of the sides spoiling it), the caps' outer halves are
//     still two arcs of the frame -- of about one radius, their middles facing away from each
//     other along the line through their centres. Their hull is the silhouette: S is set to
//     the ellipse through both arcs' outermost points along that line, as wide as their
//     radius, and way 3's tests follow (inner rim, its controls, the clean cap face).
//  5. The same drum from its near rim alone (ours): the far rim hidden (behind an occluder)
//     or too faint for an arc. The near rim's arc faces away from the body; the axis is the
//     direction, within max_rim_axis_angle of the one opposite the arc's middle, along which
//     both sides -- followed on edgels from the cap's vertices -- reach farthest (balanced
//     as way 2's, min_side_balance). S runs from the arc's outermost point to a far cap as
//     round as the arc at the sides' end; the near end is known, the rest is way 4.
// sig = evidence in pixels (each cap's supported perimeter -- the ellipse's score, or the far
// rim's supported samples; for two caps also both side lengths) x (1 - geometry /
// (6 max_angle)), where
// geometry is the sum of the six angles (L2 uses 100 / geometry, which is infinite for a
// perfect cylinder). Masking (exact, redone after every new cylinder): a cylinder is masked by
// the strongest unmasked stronger one whose bounding box overlaps its own by mask_overlap
// (IoU) or more. L1 masks by distance (the centre within a stronger cylinder's circle), which
// lets a long hypothesis over several objects mask the true ones beside it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/arcs.h"
#include "engine/ext_ellipses.h"
#include "engine/flat_hash.h"
#include "engine/geometry.h"
#include "engine/line_grouping.h"
#include "engine/status.h"

namespace gestalt {

using CylinderId = TypedId<struct CylinderTag>;

struct CylinderOptions {
  double max_angle = 0.5235987755982988;  // pi / 6, reference L2 (9.2)
  double min_side_ratio = 0.2;            // side length / cap diameter, reference L2
  double max_side_ratio = 5.0;
  // Way 2. A side chain broken by an occluder or a weak edge is shorter than the other; below
  // half of it, the far cap's place is a guess.
  double min_side_balance = 0.5;
  // Way 2. The far ends lie at least this fraction of the cap's major axis apart: perspective
  // on the rendered scenes shrinks a far cap to no less than 0.7 of the near one; a cone's
  // sides end together.
  double min_far_cap_ratio = 0.5;
  // Way 2. The predicted far rim's outer half has an edgel within 1 px along this fraction of
  // its samples (an occluded rim still shows half of it).
  double min_far_support = 0.5;
  // Way 2: the sum of its angles (the L2 six, with the sides as found, plus the angle between
  // them) at most this (rad). Each angle alone may reach max_angle; the true one-cap cylinders
  // of playground-seq sum to 0.21 (median) and 0.63 (95th percentile), the false ones -- mostly
  // a far rim placed on the wrong edge -- to 0.7-2.0 (docs/RESULTS.md, "Cylinders and cones").
  double max_one_cap_geometry = 0.8;
  // Way 2: the silhouette -- the sides, the far rim's outer half and the near cap's half
  // facing away from the body -- has one contrast sign (see Polarity, ConeOptions) at this
  // share of its edge samples or more. Off (0) by default: at 0.8 it removed a third of the
  // true cylinders of playground-seq (shaded sides change sign; docs/RESULTS.md).
  double min_polarity = 0.0;
  // Way 2 on a cap candidate (EllipseOptions::cap_partial or a strip): the body is shaded
  // across its axis (BodyShading in the .cc: the mean gradient inside the body across the
  // axis) by at least min_body_shading; on a strip (EllipseOptions::strips) also much less
  // along it, at most max_shading_along of that. A box's thin top face over its front face
  // passes for a flat cap over a body, and on a strip print passes for anything; a flat face
  // is evenly lit and print has gradients every way, a cylinder's body is curved across its
  // axis and straight along it. 55 is a ramp of 0.43 grey levels per pixel. On playground-seq
  // with strips, the true one-cap cylinders on cap candidates read a median 82 across (10th
  // percentile 68) and 0.33 along / across (90th percentile 0.5), the false ones 33 (75th
  // percentile 40) and 0.95 (10th percentile 0.54); the false ones that strips add on the
  // HOPE photos read 1.21 (10th percentile 0.67). The along test on all cap candidates cost
  // 10 of HOPE's 39 cans (printed bodies; docs/RESULTS.md). Way 1 asks both tests of a
  // cylinder with a strip cap (not of the arcs' cap candidates: two caps are evidence enough).
  double min_body_shading = 55.0;
  double max_shading_along = 0.6;
  // Masking: see above (as ConeOptions::mask_overlap).
  double mask_overlap = 0.3;
  bool one_cap = true;  // way 2 on (off: the reference's two-cap cylinders only)
  // Both ways: at most this fraction of the pixels inside the outline (shrunk to
  // interior_shrink of its size about its centroid) are edgels (see InteriorEdgeFraction).
  // Off (1) by default: true cylinders of playground-seq reach 0.15 (shading edges), and the
  // false ones are as clean; below 1 it is measured and stored (else interior() is -1).
  double max_interior_edges = 1.0;
  double interior_shrink = 0.6;
  // Way 3 on (see above).
  bool silhouettes = true;
  // Ways 3 and 4: the near cap's inner rim has an edgel within 1 px along this fraction of its
  // samples (the middle of the half rim, see kInnerRimMargin). The rim is a faint edge: on
  // playground-seq 6 views of the drum read 0.5-0.59 (their controls 0.04-0.21), and at 0.5
  // no set gained a false cylinder against 0.6 (docs/RESULTS.md); the contrast to the control
  // rims below does the separating.
  double min_inner_support = 0.5;
  // Way 3: the rim's support exceeds that of control rims beside it (kInnerRimControl) by at
  // least this much: in texture, edgels are everywhere.
  double min_inner_contrast = 0.3;
  // Way 3: S's b / a within these bounds. A silhouette of caps A x B joined by sides of 2 h
  // has b / a = A / (h + B): a drum is nearly round (playground-seq's red drum reads
  // 0.77-0.80), a longer cylinder has straight sides that no ellipse fits. Rounder
  // silhouettes are spheres, whose shading terminator is a half ellipse like an inner rim:
  // the 19 false silhouettes on clutter's reported ellipses, spheres, read above 0.85
  // (docs/RESULTS.md).
  double min_silhouette_roundness = 0.75;
  double max_silhouette_roundness = 0.85;
  // Way 3: at most this fraction of the near cap's face (kCapFaceShrink) is edgels. In a run
  // before the control rims followed the rim's normal, the drum's faces on playground-seq
  // held none in 20 of 23 views (at most 0.1), the printed rings (letters O) that passed the
  // other tests on the HOPE photos 0.07-0.25.
  double max_cap_face_edges = 0.05;
  // Way 3 on cap candidates too (EllipseOptions::cap_partial). Off: their lax partial test
  // leaves a fit too loose to place the caps by (docs/RESULTS.md).
  bool silhouettes_on_cap_candidates = false;
  // Way 4 on (see above; needs the frame's arcs, GestaltTree::Prepare).
  bool rims = true;
  // Way 5 on (see above; with way 4).
  bool near_rims = true;
  // Way 5: the near rim's radius (px) at least this. With one rim only, the inner rim's
  // samples (about 1.9 A of them, over the rim's middle) carry the hypothesis, and under
  // about 19 of them texture passes by chance: with no bound, 28 false drums on clutter at
  // 35000 cycles, all of A = 5.9-9.3 px, against the drum's 12-15 px on playground-seq
  // (docs/RESULTS.md).
  double min_near_rim_radius = 10.0;
  // Way 4: each rim's arc spans at least this (rad): the near cap's outer half and a third of
  // the far one's. On playground-seq the drum's near rim spans 140-230 degrees and the far
  // one 60-160 (where the body hides less of it), arcs of 30 degrees are everywhere in
  // texture.
  double min_rim_span = 1.0471975511965976;  // pi / 3
  // Way 4: and one of them (the near one, mostly) at least this: the wavy contours of a
  // smooth wall's JPEG banding on playground-seq make arcs of 60-100 degrees facing each
  // other 4-5 px apart.
  double min_near_rim_span = 2.0943951023931957;  // 2 pi / 3
  // Way 4: the smaller arc's radius over the larger: the caps are alike, perspective makes
  // the far one 0.75-1.0 of the near one (as kFarRimScales).
  double min_rim_radius_ratio = 0.75;
  // Way 4: each arc's middle points away from the other arc's centre within this (rad).
  // On playground-seq the drum's arcs read within 30 degrees (an arc that takes in part of a
  // side turns its middle toward that side).
  double max_rim_axis_angle = 0.6108652381980153;  // 35 degrees
  // Way 4: the body -- the pixels of S 2 px or more clear of S and of the near cap -- is a
  // smooth surface curved across the axis: at most max_rims_body_edges of its pixels are
  // edgels, and its mean gradient along the axis is at most max_rims_body_along of that
  // across it. Two arcs of a texture facing away from each other pass the rim tests, with
  // edges or flat patches between them: at 35000 cycles, the drum's bodies on playground-seq
  // read at most 0.13 edgels (6 of 44 views over 0.1), along / across 0.2-0.65 (3 of 44 views
  // 1.0 or more); the false ones on clutter's checkered floors 0.18-0.31 edgels, or along /
  // across 1.2-2.2 (docs/RESULTS.md).
  double max_rims_body_edges = 0.15;
  double max_rims_body_along = 1.0;
  // Each option in its range (the message names it), e.g. for `gestalt detect --set`.
  Status Validate() const;
};

enum class CylinderKind : uint8_t {
  kTwoCaps = 0,
  kOneCap = 1,
  kSilhouette = 2,
  kRims = 3,
  kNearRim = 4
};
const char* CylinderKindName(CylinderKind kind);

class CylinderStore {
 public:
  void Clear();
  void Reserve(std::size_t n);
  CylinderId Append(CylinderKind kind, const Ellipse& cap0, const Ellipse& cap1, uint32_t ellipse0,
                    uint32_t ellipse1, uint32_t side0, uint32_t side1, float geometry,
                    float far_support, float sig);
  uint32_t Size() const { return static_cast<uint32_t>(sig_.size()); }
  CylinderKind kind(CylinderId c) const { return kind_[c.value]; }
  // The caps: cap 0 is an ellipse of the frame; cap 1 too for kTwoCaps, else predicted.
  const Ellipse& cap(CylinderId c, int k) const { return cap_[k][c.value]; }
  // The grouper's ellipse index of each cap (cap 1 of kOneCap: CylinderId::kInvalid; for
  // kSilhouette, cap 0's index is the silhouette's ellipse and cap 1's kInvalid; kRims and
  // kNearRim: both kInvalid).
  uint32_t ellipse(CylinderId c, int k) const { return ellipse_[k][c.value]; }
  // The side lines (original line ids, see EJunctionStore): the E-junctions' lines;
  // kInvalid where a two-cap cylinder is joined by one line only.
  uint32_t side(CylinderId c, int k) const { return side_[k][c.value]; }
  float geometry(CylinderId c) const { return geometry_[c.value]; }
  // The arcs of the rims (kRims: ArcStore ids, near cap's first; kNearRim: the near one's),
  // else kInvalid.
  uint32_t arc(CylinderId c, int k) const { return arc_[k][c.value]; }
  void set_arcs(CylinderId c, uint32_t near, uint32_t far) {
    arc_[0][c.value] = near;
    arc_[1][c.value] = far;
  }
  // kOneCap: the far rim's support; kSilhouette and kRims: the inner rim's; kTwoCaps: 1.
  float far_support(CylinderId c) const { return far_support_[c.value]; }
  float sig(CylinderId c) const { return sig_[c.value]; }
  // InteriorEdgeFraction of the outline; -1 when not measured (max_interior_edges 1).
  float interior(CylinderId c) const { return interior_[c.value]; }
  // Polarity::consistency of way 2's silhouette; -1 when not measured (min_polarity 0).
  float polarity(CylinderId c) const { return polarity_[c.value]; }
  void set_polarity(CylinderId c, float v) { polarity_[c.value] = v; }
  // The body's shading across its axis: way 2's (CylinderOptions::min_body_shading), ways 3
  // and 4 over the body's pixels (max_rims_body_along); -1 when not measured.
  float shading(CylinderId c) const { return shading_[c.value]; }
  void set_shading(CylinderId c, float v) { shading_[c.value] = v; }
  void set_interior(CylinderId c, float v) { interior_[c.value] = v; }
  // Ways 3 and 4: the edgels per pixel of the body (tested for way 4,
  // CylinderOptions::max_rims_body_edges); -1 when not measured.
  float body_edges(CylinderId c) const { return body_edges_[c.value]; }
  void set_body_edges(CylinderId c, float v) { body_edges_[c.value] = v; }
  CylinderId masked_by(CylinderId c) const { return masked_by_[c.value]; }
  bool masked(CylinderId c) const {
    return masked_by_[c.value].valid() || claimed_by_cube_[c.value] != CylinderId::kInvalid;
  }
  void set_masked_by(CylinderId c, CylinderId by) { masked_by_[c.value] = by; }
  // The cube whose place a cylinder on a cap candidate takes (ClaimByCylinders), or kInvalid.
  uint32_t claimed_by_cube(CylinderId c) const { return claimed_by_cube_[c.value]; }
  void set_claimed_by_cube(CylinderId c, uint32_t cube) { claimed_by_cube_[c.value] = cube; }
  // Convex hull of both caps (kOutlinePoints each): the evaluator's outline.
  std::vector<Vec2> Outline(CylinderId c) const;
  // The same without allocating: the caps' points into `points` (room for 2 kOutlinePoints),
  // the hull into `hull` (room for 4 kOutlinePoints); returns the hull's vertex count.
  std::size_t OutlineInto(CylinderId c, std::span<Vec2> points, std::span<Vec2> hull) const;
  static constexpr int kOutlinePoints = 32;  // per cap: the hull is within 0.5 % of the curve
  std::vector<std::size_t> ColumnSizes() const;

 private:
  std::vector<CylinderKind> kind_;
  std::array<std::vector<Ellipse>, 2> cap_;
  std::array<std::vector<uint32_t>, 2> ellipse_, side_, arc_;
  std::vector<float> geometry_, far_support_, interior_, polarity_, shading_, body_edges_, sig_;
  std::vector<CylinderId> masked_by_;
  std::vector<uint32_t> claimed_by_cube_;
};

class CylinderFormer {
 public:
  // `gradient` (may be empty: no polarity test) must outlive the frame's use.
  void Prepare(const CylinderOptions& options, const uint8_t* edges, int width, int height,
               const EdgeMapView& gradient);
  // Room for `cylinders` hypotheses, `keys` tried pairs (way 2) and `rim_arcs` arcs that may
  // be rims (way 4) per frame.
  void Reserve(uint32_t cylinders, uint32_t keys, uint32_t rim_arcs);
  uint32_t rim_arcs() const { return static_cast<uint32_t>(rim_arcs_.size()); }
  uint32_t keys() const { return static_cast<uint32_t>(tried_.Size()); }
  // A new E-junction: the cylinders it completes go to the store and their ids to `out`
  // (cleared first).
  void OnEJunction(const LineGrouper& g, EJunctionId j, std::vector<CylinderId>& out);
  // A new collinearity lengthens the side chains through it: their E-junctions are tried
  // again (a cylinder with the longer sides masks the shorter one).
  void OnCollinearity(const LineGrouper& g, CollinearityId c, std::vector<CylinderId>& out);
  // Way 3 (CylinderOptions::silhouettes) over all registered ellipses and way 4
  // (CylinderOptions::rims) over the pairs of `arcs` (may be null: no way 4); once per frame,
  // before growth. New cylinders go to `out` (cleared first).
  void OnEllipses(const LineGrouper& g, const ArcStore* arcs, std::vector<CylinderId>& out);
  const CylinderStore& cylinders() const { return store_; }
  CylinderStore& mutable_cylinders() { return store_; }

 private:
  void Consider(const LineGrouper& g, EJunctionId j, std::vector<CylinderId>& out);
  void TryTwoCaps(const LineGrouper& g, EJunctionId a, EJunctionId b, std::vector<CylinderId>& out);
  void TryOneCap(const LineGrouper& g, EJunctionId a, EJunctionId b, std::vector<CylinderId>& out);
  void TrySilhouette(const LineGrouper& g, uint32_t e, std::vector<CylinderId>& out);
  void TryRims(const ArcStore& arcs, std::vector<CylinderId>& out);
  void TryNearRims(const ArcStore& arcs, std::vector<CylinderId>& out);
  // Way 5: how far (px) a side reaches from `from` along u on edgels, at most `longest`.
  double SideReach(Vec2 from, Vec2 u, double longest) const;
  // Ways 3 and 4 once S is known: the caps from the inner rim, the face test; the new
  // cylinder's id, or kInvalid. `evidence`: the silhouette's supported perimeter (px).
  CylinderId FormFromSilhouette(const Ellipse& s, CylinderKind kind, uint32_t ellipse,
                                double evidence, double min_ratio, double near_side,
                                std::vector<CylinderId>& out);
  // The L2 angle and length checks for caps whose vertices match as va[k] -> vb[k]; returns
  // the sum of the six angles, or a negative value when a check fails.
  double Geometry(const std::array<Vec2, 2>& va, const std::array<Vec2, 2>& vb, Vec2 axis_a,
                  Vec2 axis_b, double a_a, double a_b) const;
  bool Known(uint32_t e0, uint32_t e1, uint32_t s0, uint32_t s1, Vec2 far) const;
  void Mask();
  // The edge map dilated by the 3 x 3 window of EdgeNear (clipped at the border the same way),
  // so that EdgeNear(edges_, w, h, p) is near[RoundToPixel(p.y) * w + RoundToPixel(p.x)] for p
  // inside the image: built at the first use in a frame (way 2's far-rim search tests up to
  // 3 scales x 49 positions x 192 rim samples per try, 9 pixels each before).
  const uint8_t* NearMap();

  CylinderOptions options_;
  const uint8_t* edges_ = nullptr;
  EdgeMapView gradient_;
  int width_ = 0, height_ = 0;
  CylinderStore store_;
  std::vector<uint32_t> order_;
  FlatHashMap64 tried_;             // way 2: pairs of E-junctions and chain ends tried
  std::vector<uint32_t> rim_arcs_;  // way 4: the arcs that may be rims
  std::vector<uint8_t> near_;       // NearMap(), valid when near_ready_
  bool near_ready_ = false;
};

}  // namespace gestalt
