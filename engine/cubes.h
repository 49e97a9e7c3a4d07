// Cubes: three faces of a cuboid meeting in one vertex (reference vs3-algorithms.md section 8).
//
// Two ways to a cube, both on the arrival of a new flap (and, for the second, of a new
// L-junction):
//  1. Three flaps made of three rectangles pairwise (8.1): F = {A, B}, F1 = {A, X}, F2 = {B, X}.
//     The 12 rectangle corners merge into the 7 visible vertices (1 shared by three faces, 3
//     by two, 3 by one); anything else is not a cube.
//  2. A flap closed by an L-junction (8.2): for each end C of the flap's shared edge, the third
//     face would be the parallelogram C, oR(C), oR'(C) and P = oR(C) + oR'(C) - C. An L-junction
//     within close_radius of P whose arms point at oR(C) and oR'(C) (within close_angle)
//     closes it -- one that exists already, or one that the search finds later (the flap stays
//     a candidate). Decision: the reference collects candidate lines along arm and
//     collinearity chains from the flap's outer corners; we test the corner geometrically,
//     which finds the same junction without the chain walk.
// Geometry: centre vertex C, its neighbours V1..V3, the far corners F12, F23, F31 of the three
// faces; the hidden vertex is the mean of F12 + k (V3 - C), F23 + k (V1 - C), F31 + k (V2 - C),
// with k = hidden_shortening (reference 0.9, perspective shortening).
// Tests (8.3): parallelity = sum over the 3 edge directions of the undirected angle between
// each pair of the 3 visible parallel edges, masked above max_parallelity; edge-length ratio
// between directions outside [1 / max_ratio, max_ratio] masked. sig = sum of flap sigs /
// (2 parallelity) (way 2: 3 sig(flap) / (2 parallelity)). Masking (incremental, exact): cube i
// is masked by the strongest valid j stronger than i whose outline covers at least
// CubeOptions::mask_overlap of i's (decision; the reference: whose centre lies within i's
// radius, mask_overlap 0; way 6 below: a cube's seen faces in place of its outline); decision:
// "stronger" compares Evidence() first and sig second (the reference compares sig only, and builds
// way-2 cubes only where no way-1 cube exists).
//  3. Decision (beyond the reference): every flap is also a cuboid seen with two faces
//     (kTwoFaces; its silhouette is the flap's outline), with sig = two_face_weight * sig(flap)
//     -- below the cubes of ways 1 and 2 (which divide 3 flap sigs by 2 parallelity, a few
//     tenths of a radian), so a three-face cube of the same object masks it. Seen from an
//     edge-on or low viewpoint a cuboid shows two faces; the reference finds no cube there.
//  4. Decision (beyond the reference): way 2 also closes a flap on edge evidence alone, when
//     both predicted edges of the third face, oR(C) -> P and oR'(C) -> P, are covered by
//     edgels (within 1 px) over at least min_edge_support of their pixels -- the third face's
//     edges are in the image from the start, while its corner junction may come late or never
//     (a short, foreshortened top face often yields no L-junction).
//  5. Decision (beyond the reference): a closure that is a cuboid's silhouette. Seen with three
//     faces, a cuboid's outline is a hexagon whose opposite sides are parallel (exactly so in
//     a parallel projection, nearly so in perspective), whatever the contrast between its
//     faces. Dark or uniformly coloured boxes show their silhouette long before, or instead
//     of, the faint inner edges the faces' closures need. On every new closure: its vertices
//     (junction points) are reduced to the corners where the outline turns by at least
//     silhouette_min_turn; six corners whose three pairs of opposite sides are parallel
//     within silhouette_max_angle, of comparable length and each covered by edgels over
//     min_edge_support of its pixels (a curved outline, e.g. a lying cylinder's ends, leaves
//     its chords) make a cuboid. The three-face vertex C is where the faces' parallelograms
//     predict it, C = V1 + V2 - F12 averaged over the faces, for each of the two ways to
//     assign alternate corners to V1..V3; the way whose inner edges C -> Vi are better covered
//     by edgels is kept. A hexagon around a detected ellipse of about its area is that
//     ellipse's polygon and makes no cube. sig = 10 * mean side support * 100 exp(-(sum of the 3
//     pair angles) / 20 deg), the scale of a rectangle's (support x parallelity), below a flap of
//     two faces.
//  6. Decision (beyond the reference): way 2 also closes a flap F = {E, X} on a strip of its
//     third face. A box behind another shows two faces whole and the third cut off by the
//     occluder's edge; the strip left is a rectangle Y that makes a flap {E, Y} with E along
//     E's other edge at C (C, e = oE(C) within the merge tolerance of that flap's common edge),
//     whose sides leave C and e along C -> x = oX(C) (within close_angle) and both end short
//     of x (CubeOptions::max_cut_fraction); X and Y make no flap (else way 1 holds), and both
//     flaps bend and have folds that end (as way 2 asks). The cube is way 2's, F23 = e + x - C,
//     sig = 3 sig(F) / (2 parallelity); its parts are F and {E, Y}. A corner that way 2 or 4
//     closes first keeps their cube (its far corner or edges are seen: nothing hides it). The
//     outline holds the hidden part of the third face, which lies behind the occluder, so
//     masking measures this cube's overlaps on the three faces seen (CubeStore::seen_faces),
//     in both directions. Seen on playground-seq: the red box behind the gold one, found in
//     frames 127-147, whose two-face cubes the gold box's cubes masked (docs/RESULTS.md, "Cut
//     faces").
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "engine/closures.h"
#include "engine/cylinders.h"
#include "engine/flaps.h"
#include "engine/flat_hash.h"
#include "engine/geometry.h"
#include "engine/line_grouping.h"
#include "engine/rectangles.h"

namespace gestalt {

using CubeId = TypedId<struct CubeTag>;

struct CubeOptions {
  // Reference 8.3: parallelity above 3.0 rad over 4 x 3 edge pairs masks; we sum the 3 pairs
  // of the 3 visible edges of each direction (9 pairs), so 3.0 * 9 / 12.
  double max_parallelity = 2.25;
  // Reference 8.3 maxRatio: a direction's mean edge more than 5 times another's masks.
  double max_ratio = 5.0;
  // sig divides by 2 parallelity; a drawn cube can be exactly parallel (0.05 rad ~ 3 deg).
  double min_parallelity = 0.05;
  // Masking (decision beyond the reference, which masks cube i by a stronger j whose centre
  // lies within i's radius): j masks i when j's outline covers at least this fraction of
  // i's. A box half hidden behind another, or standing on top of it, has its centre within
  // the other's radius, though the two outlines meet along an edge only; a weaker hypothesis
  // of the same box (one of its faces, a sliver, a duplicate) lies mostly inside the
  // stronger one. 0.3 from the cube outputs of the three synthetic sets at 50 ms,
  // re-masked offline (docs/RESULTS.md, "Masking by overlap"). 0: the reference's rule.
  double mask_overlap = 0.3;
  // Reference 8.1: hidden-vertex prediction scale (perspective shortening).
  double hidden_shortening = 0.9;
  // Corners of different faces closer than this fraction of the shortest face side (or
  // merge_min_px) are one vertex.
  double merge_fraction = 0.3;
  double merge_min_px = 4.0;
  // Way 2: the closing L-junction lies within max(close_min_px, close_fraction * shorter
  // predicted edge) of the predicted corner, its arms within close_angle of the edges.
  double close_fraction = 0.25;
  double close_min_px = 3.0;
  double close_angle = 0.3490658503988659;  // 20 deg, the rectangles' parallelity scale
  // A cube whose 6 outline vertices each lie within max(duplicate_min_px, duplicate_fraction
  // * radius) of a vertex of an earlier cube is that cube again and is not created (as for
  // rectangles: the first stands).
  double duplicate_fraction = 0.1;
  double duplicate_min_px = 3.0;
  // Way 3: a two-face cuboid weighs sig(flap) times this (see above; 1 keeps it below the
  // three-face cubes of the same flap, whose sig is 3 sig(flap) / (2 parallelity)).
  double two_face_weight = 1.0;
  bool two_faces = true;  // create way-3 hypotheses at all
  // Way 4: both predicted edges this well covered by edgels (the rectangles' support bar, 6
  // of 10), each at least min_edge_px long (shorter ones are covered by the flap's own edges
  // near the corner).
  double min_edge_support = 0.6;
  double min_edge_px = 5.0;
  // On by default since flaps need a bend between their faces (FlapOptions::min_bend): at
  // 35000 cycles it then kept playground-seq's 237 cubes with 12 instead of 18 false ones
  // (mean IoU 0.908 -> 0.932) and gave playground 61 instead of 60 with 7 instead of 8.
  // Before the bend test it cost playground-seq 15 cubes (docs/RESULTS.md).
  bool edge_closing = true;
  // Way 5 (header): a closure vertex where the outline turns by less than this is no
  // silhouette corner. 15 deg: the fitted-line noise that collinearities bridge at a few
  // degrees, with room; a cuboid's six silhouette corners turn by 60 deg on average.
  double silhouette_min_turn = 0.2617993877991494;  // 15 deg
  // Opposite silhouette sides parallel within this (perspective converges them a little).
  double silhouette_max_angle = 0.3490658503988659;  // 20 deg
  // Opposite sides' lengths within this ratio (parallel projection: equal).
  double silhouette_max_length_ratio = 2.0;
  // A hexagon that holds silhouette_ellipse_inside of a detected ellipse's outline, with
  // areas within silhouette_ellipse_area of each other, is that ellipse's polygon (the lines
  // fitted along a cylinder's cap meet outside it), not a box.
  double silhouette_ellipse_inside = 0.9;
  double silhouette_ellipse_area = 1.5;
  bool silhouettes = true;  // create way-5 hypotheses at all
  // Way 3: a cuboid's faces are bounded by steps of brightness -- its outline against the
  // background and the fold between two faces -- not by thin painted lines, which a tiled
  // floor's grout or a plank floor's joints draw as flaps just as well. EdgeStep (across each
  // of the flap's seven edges, the gradient along the normal averaged over the edge's middle,
  // summed over the offsets within kEdgeStepReachPx, over the sum of its magnitudes: 1 for a
  // step, 0 for a thin line of either polarity), averaged over the edges weighted by length
  // times contrast (the magnitudes' sum: an edge with no profile, a side that runs across a
  // plain face, says nothing), must reach this, or the two-face cube is kept invalid (masked).
  // The reported true two-face cubes read 0.52 or more on the three synthetic sets and 0.46 or
  // more on the HOPE photos (print beside the edges); 0.4 keeps them (docs/RESULTS.md, "Edge
  // steps"). 0: off.
  double min_edge_step = 0.4;
  // Way 3, a flap without a bend (a thin top seen from its height): its thick face is a box's
  // flat front, evenly lit, and not a standing cylinder's body, whose outline under its flat
  // cap nests the same rectangles and which is shaded across its axis. FrontShading (the mean
  // |gradient| over the face's middle, edge pixels left out, along the common edge or across
  // it, whichever is larger: a lying cylinder seen along its axis shades across) at or above
  // this keeps the two-face cube invalid: CylinderOptions::min_body_shading's bar (55, the
  // cylinders' test of a body under a flat cap), from the other side.
  double max_front_shading = 55.0;
  // Across classes (ClaimByCylinders): a cube of the weakest evidence (two faces, a
  // silhouette) whose box overlaps an unmasked cylinder's by this IoU or more is that
  // cylinder -- its body and cap found as two "faces", or its outline cut into six lines.
  // On playground-seq at 50 ms it removed 9 false cubes and no true one (docs/RESULTS.md).
  double cylinder_overlap = 0.5;
  // Decision: does a cube of the weakest evidence (two faces, a silhouette) claim a cylinder on
  // a cap candidate (ClaimByCylinders)? Both are the weakest hypotheses of their kinds, so
  // neither takes the other's place; both are reported. On playground-seq two-face cubes made
  // of the standing cylinder's body and the floor beside it took its one-cap cylinder and
  // the cap with it. Off, at 35000 cycles (docs/RESULTS.md, "Weak claims"): cylinders
  // 345 / 25 -> 349 / 28 (TP / FP), 32 / 5 -> 34 / 5, 32 / 27 -> 33 / 31 on playground-seq,
  // playground and clutter, playground-seq's ellipses 121 / 8 -> 124 / 8; cubes unchanged.
  bool weak_cubes_claim = false;
  // Way 6 (header): a flap closed by the visible part of its third face, which an occluder
  // cuts -- a box behind another shows two whole faces and a strip of the third. The strip's
  // sides reach at most max_cut_fraction of the way along the whole face's edge from the
  // common corner: 1 - merge_fraction, since one that reaches further ends within
  // merge_fraction of the edge's length from its far corner, about where way 1 merges corners
  // into one vertex: it is the whole face. false: off.
  bool cut_faces = true;
  double max_cut_fraction = 0.7;
  // Way 3: the fold between a cuboid's two faces ends at the outline's corners; a line of a
  // tiled or checkered floor runs on through them. A two-face cube whose common edge is
  // covered by edgels (min_edge_support, within 1 px) beyond both of its ends, from
  // kFoldExtensionSkipPx past each end over this fraction of its length (at least
  // min_edge_px), is kept invalid, and its flap closes no cube by way 2. At 35000 cycles
  // (docs/RESULTS.md, "Folds that run on"): clutter 33 / 56 -> 32 / 26 true / false cubes,
  // playground 66 / 5 -> 66 / 4, playground-seq 361 / 12 -> 361 / 10; 0.2 removes fewer. 0: off.
  double fold_extension = 0.1;
};

// FoldRunsOn starts this far past each end of the common edge: clear of the blur of the
// corner, where the outline's other edges meet it (the gradient operator's 2 px, plus 1).
inline constexpr double kFoldExtensionSkipPx = 3.0;

// EdgeStep: the profile across an edge reaches this far (px) to each side, the gradient
// operator's 2 px (kernels/edges.h) beyond a thin line up to 4 px wide, and is averaged over
// the edge's middle kEdgeStepMiddle (clear of the corners, where other edges cross the
// profile), at one sample per pixel and at least kEdgeStepMinSamples.
inline constexpr int kEdgeStepReachPx = 6;
inline constexpr double kEdgeStepMiddle = 0.6;
inline constexpr int kEdgeStepMinSamples = 4;

// FrontShading samples cross lines at these fractions of the way from the common edge to the
// face's far side, each over the middle kFrontShadingWidth of its length: the cylinders'
// BodyShading stations and width (engine/cylinders.cc), clear of the outline's blur.
inline constexpr double kFrontShadingStations[] = {0.25, 0.4, 0.55, 0.7};
inline constexpr double kFrontShadingWidth = 0.6;

enum class CubeKind : uint8_t { kThreeFlaps = 0, kClosedFlap = 1, kTwoFaces = 2, kSilhouette = 3 };
// How much a kind has seen: three rectangles (2) > a flap closed by a corner (1) > two faces
// or a silhouette (0). Masking compares evidence first, then sig; a cube duplicates only one
// with as much.
int Evidence(CubeKind k);

// Vertex layout (kTwoFaces: v[0] = v[7] = the shared edge's midpoint, v[1], v[2] = its ends,
// v[3..6] = the outer corners): v[0] = C (three faces), v[1..3] = V1..V3 (two faces), v[4] = F12,
// v[5] = F23, v[6] = F31 (one face), v[7] = the hidden vertex (estimated).
struct CubeGeometry {
  std::array<Vec2, 8> v;
};

// Three faces as quadrilaterals (corners in order): what was seen of a cube with a cut face.
using SeenFaces = std::array<std::array<Vec2, 4>, 3>;

class CubeStore {
 public:
  void Clear();  // keeps the columns' capacity
  void Reserve(std::size_t cubes);
  // CubeOptions::mask_overlap for the cubes appended from now on (0: the reference's rule).
  void set_mask_overlap(double overlap) { mask_overlap_ = overlap; }
  // `edge_step`: for kTwoFaces, the flap's EdgeStep (CubeOptions::min_edge_step); -1: not
  // measured. `fold_runs_on`: for kTwoFaces, the flap's fold runs on (CubeOptions::
  // fold_extension), which keeps the cube invalid. `front_shading`: for kTwoFaces of a flap
  // without a bend, FrontShading (CubeOptions::max_front_shading); -1: not measured.
  // `seen_faces`: for a cube whose third face an occluder cuts (way 6), its three faces as
  // seen; masking then measures overlaps on them, not on the outline, whose hidden part lies
  // behind the occluder (CubeOptions::cut_faces).
  CubeId Append(CubeKind kind, const CubeGeometry& geo, const std::array<uint32_t, 3>& flaps,
                uint32_t closing_l, double parallelity, double ratio, double sig, bool valid,
                double edge_step = -1, bool fold_runs_on = false, double front_shading = -1,
                const SeenFaces* seen_faces = nullptr);
  uint32_t Size() const { return static_cast<uint32_t>(kind_.size()); }
  CubeKind kind(CubeId c) const { return kind_[c.value]; }
  // The mean of the 6 outline vertices and their largest distance from it (the reference's
  // masking test, CubeOptions::mask_overlap 0).
  Vec2 centre(CubeId c) const { return centre_[c.value]; }
  float radius(CubeId c) const { return radius_[c.value]; }
  const CubeGeometry& geometry(CubeId c) const { return geo_[c.value]; }
  // Flaps used (way 2: one flap, the other two entries invalid; way 6: the closed flap and the
  // cut face's flap, the third invalid).
  uint32_t flap(CubeId c, int k) const { return flaps_[c.value][k]; }
  uint32_t closing_l_junction(CubeId c) const { return closing_l_[c.value]; }
  float parallelity(CubeId c) const { return parallelity_[c.value]; }
  float ratio(CubeId c) const { return ratio_[c.value]; }
  float sig(CubeId c) const { return sig_[c.value]; }
  float edge_step(CubeId c) const { return edge_step_[c.value]; }
  float front_shading(CubeId c) const { return front_shading_[c.value]; }
  bool fold_runs_on(CubeId c) const { return fold_runs_on_[c.value] != 0; }
  // Way 6: the faces seen (the third one cut by an occluder); null for every other cube.
  const SeenFaces* seen_faces(CubeId c) const {
    const uint32_t k = seen_index_[c.value];
    return k == kNoSeenFaces ? nullptr : &seen_faces_[k];
  }
  // Passed the geometry tests (8.3; a two-face cube: the edge step, CubeOptions::min_edge_step,
  // and a fold that ends, CubeOptions::fold_extension); invalid cubes are kept but masked.
  bool valid(CubeId c) const { return valid_[c.value] != 0; }
  CubeId masked_by(CubeId c) const { return CubeId(masked_by_[c.value]); }
  bool masked(CubeId c) const {
    return !valid(c) || masked_by_[c.value] != CubeId::kInvalid ||
           claimed_by_[c.value] != CubeId::kInvalid;
  }
  // The cylinder whose place a weak cube takes (ClaimByCylinders), or kInvalid.
  uint32_t claimed_by(CubeId c) const { return claimed_by_[c.value]; }
  void set_claimed_by(CubeId c, uint32_t cylinder) { claimed_by_[c.value] = cylinder; }
  // Convex hull of the 7 visible and the hidden vertex: the cuboid's silhouette.
  std::vector<Vec2> Outline(CubeId c) const;
  std::vector<std::size_t> ColumnSizes() const {
    return {kind_.size(),          geo_.size(),       flaps_.size(),        closing_l_.size(),
            parallelity_.size(),   ratio_.size(),     sig_.size(),          edge_step_.size(),
            front_shading_.size(), valid_.size(),     fold_runs_on_.size(), centre_.size(),
            radius_.size(),        hull_.size(),      hull_size_.size(),    hull_area_.size(),
            hull_radius_.size(),   masked_by_.size(), claimed_by_.size(),   seen_index_.size()};
  }

 private:
  static constexpr uint32_t kNoSeenFaces = 0xFFFFFFFFu;
  void MaskNew(uint32_t k);
  // The area two cubes' seen regions share: their outlines', or a cut-face cube's seen faces.
  double SeenIntersection(uint32_t a, uint32_t b) const;
  // The fraction of cube i's seen region (outline, or seen faces) that an intersection of this
  // area covers (MaskNew).
  double Covered(uint32_t i, double intersection) const;
  double mask_overlap_ = 0.3;  // CubeOptions::mask_overlap
  std::vector<CubeKind> kind_;
  std::vector<CubeGeometry> geo_;
  std::vector<std::array<uint32_t, 3>> flaps_;
  std::vector<uint32_t> closing_l_;
  std::vector<float> parallelity_, ratio_, sig_, edge_step_, front_shading_;
  std::vector<uint8_t> valid_, fold_runs_on_;
  std::vector<Vec2> centre_;
  std::vector<float> radius_;
  // The outline (convex hull of the 8 vertices), its area and its reach from centre_.
  std::vector<std::array<Vec2, 8>> hull_;
  std::vector<uint8_t> hull_size_;
  std::vector<float> hull_area_, hull_radius_;
  std::vector<uint32_t> masked_by_;
  std::vector<uint32_t> claimed_by_;
  // Per cube: an index into seen_faces_ and seen_faces_area_ (their summed areas, on which
  // masking measures such a cube's share), kNoSeenFaces for none.
  std::vector<uint32_t> seen_index_;
  std::vector<SeenFaces> seen_faces_;
  std::vector<float> seen_faces_area_;
};

// Across classes, redone from scratch: every unmasked cube of evidence 0 whose bounding box
// overlaps an unmasked cylinder's by `overlap` (IoU) or more is claimed by it (masked) --
// unless that cylinder stands on a cap candidate (weak[k] != 0; an empty span: none does).
// Then every unmasked cylinder on a cap candidate whose box lies in a still unmasked cube's
// box by `overlap` of its area or more is claimed by that cube (the one holding most of it): a
// partial ellipse on a box's outline is likelier a box's corner than a cap. Only cubes of
// evidence 1 or more claim so, unless `weak_cubes_claim` (CubeOptions).
void ClaimByCylinders(CubeStore& cubes, CylinderStore& cylinders, std::span<const uint8_t> weak,
                      double overlap, bool weak_cubes_claim = false);

class CubeFormer {
 public:
  // `edges`: one byte per pixel, non-zero where an edgel lies (row-major, width x height);
  // must outlive the former's use (way 4 reads it).
  // `gradient` (optional): the frame's gradient, for the two-face cubes' edge steps; without
  // it they are not measured (and pass).
  void Prepare(const CubeOptions& options, const uint8_t* edges, int width, int height,
               const EdgeMapView& gradient = {});
  void OnFlap(const LineGrouper& g, const RectangleStore& rects, const FlapStore& flaps, FlapId f,
              std::vector<CubeId>& created);
  void OnLJunction(const LineGrouper& g, const FlapStore& flaps, uint32_t l,
                   std::vector<CubeId>& created);
  // Way 5: is the new closure a cuboid's silhouette?
  void OnClosure(const LineGrouper& g, const ClosureStore& closures, ClosureId c,
                 std::vector<CubeId>& created);
  const CubeStore& cubes() const { return store_; }
  CubeStore& mutable_cubes() { return store_; }
  const CubeOptions& options() const { return options_; }
  // Room for `cubes` cubes, `keys` three-flap cubes tested for duplicates, `candidates`
  // flap corners waiting for a closing L-junction (way 2), `flaps` flaps (the rectangle
  // pair table) and closures of `closure_lines` lines (way 5). Never shrinks.
  void Reserve(uint32_t cubes, uint32_t keys, uint32_t candidates, uint32_t flaps,
               uint32_t closure_lines);
  uint32_t keys() const { return static_cast<uint32_t>(seen_.Size()); }
  uint32_t candidates() const { return static_cast<uint32_t>(candidates_.size()); }

  // Fills the vertex layout's derived parts (hidden vertex) and runs the 8.3 tests; returns
  // false if the geometry fails them. Exposed for tests.
  static bool Measure(const CubeOptions& options, CubeGeometry& geo, double& parallelity,
                      double& ratio);

 private:
  struct Candidate {
    uint32_t flap;
    int centre;  // which inner corner is C
    Vec2 predicted;
    double radius;
    Vec2 to_r, to_q;  // predicted edge directions from P towards oR(C), oR'(C)
    bool closed;
  };
  bool TryClose(const LineGrouper& g, const FlapStore& flaps, Candidate& c, uint32_t l,
                std::vector<CubeId>& created);
  // Way 6: closes flap `whole` = (E, X) by `cut` = (E, Y), Y a strip of the third face along
  // X's edge at their common corner of E; true if a cube (or its duplicate) stands there.
  bool TryCutFace(const RectangleStore& rects, const FlapStore& flaps, FlapId whole, FlapId cut,
                  RectangleId shared, std::vector<CubeId>& created);
  void FromThreeRectangles(const RectangleStore& rects, const FlapStore& flaps,
                           const std::array<uint32_t, 3>& flap_ids,
                           const std::array<RectangleId, 3>& r, std::vector<CubeId>& created);
  // Corners of these rectangles this close are one vertex (CubeOptions::merge_fraction,
  // merge_min_px, of the shortest side).
  double MergeTolerance(const RectangleStore& rects, const std::array<RectangleId, 3>& r) const;
  // Is there an earlier cube with at least this kind's evidence at the same vertices?
  bool Duplicate(const CubeGeometry& geo, CubeKind kind) const;
  double EdgeSupport(Vec2 a, Vec2 b) const;
  // Does the side a -> b run on as edgels beyond both ends (CubeOptions::fold_extension)?
  bool RunsOn(Vec2 a, Vec2 b) const;
  // Ways 2 and 3: does flap f's common edge -- merged, or either rectangle's own side -- run on?
  bool FoldRunsOn(const RectangleStore& rects, const FlapStore& flaps, FlapId f) const;
  // The mean |gradient| over the middle of the flap's thicker face, along the common edge or
  // across it, whichever is larger (CubeOptions::max_front_shading); -1 without a gradient
  // or samples.
  double FrontShading(const FlapGeometry& geo) const;
  // How step-like the brightness across segment a-b is (CubeOptions::min_edge_step), -1
  // without a gradient or inside kEdgeStepReachPx of the border all along; `contrast`: the
  // profile's summed magnitudes per sample. FlapEdgeStep: over the flap's seven edges,
  // weighted by length times contrast.
  double EdgeStep(Vec2 a, Vec2 b, double* contrast = nullptr) const;
  double FlapEdgeStep(const FlapGeometry& geo) const;
  CubeOptions options_;
  const uint8_t* edges_ = nullptr;
  EdgeMapView gradient_;
  int width_ = 0, height_ = 0;
  CubeStore store_;
  std::vector<Vec2> outline_;  // scratch for OnClosure
  std::vector<Candidate> candidates_;
  // OnFlap's scratch: earlier flaps sharing a rectangle (the second entry) with the new one
  // and no third flap between their other rectangles, for way 6.
  std::vector<std::pair<uint32_t, uint32_t>> cut_pairs_;
  // Per flap id, FoldRunsOn as OnFlap found it (way 6 reads the earlier flaps'); 2: not seen.
  std::vector<uint8_t> flap_fold_runs_on_;
  FlatHashMap64 flap_of_pair_;  // sorted rectangle ids (min << 32 | max) -> the first flap
  FlatHashMap64 seen_;
};

}  // namespace gestalt
