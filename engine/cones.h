// Cones (reference vs3-algorithms.md 9.3): a base ellipse, an apex, and two side lines from
// the apex to the base's vertices. Two ways:
//  1. Ellipse base (the reference): two side lines (or collinearity chains) attached to
//     different vertices of one ellipse by E-junctions whose far ends meet -- the chains' far
//     ends lie within the apex gap of their lines' intersection (the reference asks for an
//     L-junction there; thin cones meet at an angle below the collinearity angle, where the
//     reference makes no junction at all). Triggered by a new E-junction.
//  2. Drawn base (ours): a tip -- an apex junction, or an L-junction for wide cones -- whose
//     two side chains are of similar length (min_side_balance) and whose far ends are joined
//     by the front half of a base ellipse, found on the edge map: the flattest half-ellipse
//     over the chord between the far ends, bulging away from the apex, with an edgel within
//     1 px along min_base_support of it. The rendered cones' bases are 7-12 px wide and 1.3-4 px
//     deep at VGA (shared/data/synth ground truth): too small for the ellipse stage, which
//     stops at a perimeter of 45 px. Triggered by a new apex or L-junction.
// Both ways: the reference's geometry check -- the apex outside the circle through the base
// vertices, each side within max_fold (folded) of the base axis' normal, and the two unfolded
// angles within max_asymmetry of each other. Quirk 5 fixed: sig rewards symmetry,
//   sig = evidence x (1 - |theta0 - theta1| / max_asymmetry),
// with evidence in pixels: the base's supported length (way 2) or the ellipse's score (way 1;
// the reference's sig(ellipse)) -- long sides are no evidence of a cone, the longest tips are
// bands. Reference "a < 10 px" is min_ellipse_a. Masking: cone i is masked by the strongest
// unmasked stronger cone whose bounding box overlaps i's by mask_overlap (IoU) or more. The
// reference masks by distance (another base centre within i's height), which lets any stronger
// tip on a neighbouring object mask a true cone: during development, at 100000 cycles on
// playground-seq, it masked 23 of the 126 true cones found.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ext_ellipses.h"
#include "engine/geometry.h"
#include "engine/line_grouping.h"
#include "engine/status.h"

namespace gestalt {

using ConeId = TypedId<struct ConeTag>;

struct ConeOptions {
  // Reference 9.3 rejects base ellipses with a < 10 px; ours reach down to the ellipse
  // stage's smallest (perimeter 45 px, a >= 7 px), so the bound is that of the stage.
  double min_ellipse_a = 5.0;
  double max_fold = 1.3;       // reference 9.3 (rad)
  double max_asymmetry = 0.3;  // reference 9.3 (rad)
  // Way 2: the shorter side chain is at least this fraction of the longer (an isosceles
  // silhouette; perspective on the rendered scenes keeps it above 0.85).
  double min_side_balance = 0.6;
  // Way 2: the base half-ellipse (see above) must be covered along this fraction of it.
  // The front half of a cone's base rim is never hidden by the cone itself: during
  // development, with 0.6, false cones on playground-seq had a median support of 0.74 against
  // 1.0 for true ones (0.9 at the 10th percentile); docs/RESULTS.md, "Cylinders and cones",
  // has the ablation of the final code (0.6: precision 0.969, 0.85: 0.984, 0.9: recall -0.07).
  double min_base_support = 0.85;
  // Way 2: base depths tried, up to this fraction of the base's half-width (a camera at most
  // 30 degrees above the base plane: b / a = sin 30).
  double max_base_depth = 0.5;
  // Way 2: the base is at least this wide (px): below it, any two close line ends would do.
  double min_base_px = 6.0;
  // The sides' ends lie within max(min_apex_gap_px, max_apex_gap x side) of the apex (as the
  // grouper's apex junctions, LineGroupingOptions): way 1 the chains' far ends, way 2 the
  // lines at the tip (side: the line's own length; an L-junction's corner can lie far beyond
  // the short pieces of a curve).
  double min_apex_gap_px = 4.0;
  double max_apex_gap = 0.2;
  // Masking: two hypotheses of one cone overlap by far more than this; cones side by side
  // (their boxes touch) far less.
  double mask_overlap = 0.3;
  // Way 2: the sides and the base have one contrast sign (see Polarity) at this share of their
  // edge samples or more. The true cones of playground-seq score 0.97 or more; during
  // development it removed 60 % of the false cones at 0.8. With the later tip tests it still
  // lifts precision from 0.953 to 0.984 (docs/RESULTS.md, "Cylinders and cones").
  double min_polarity = 0.9;
  // Way 2: the angle at the tip between the far ends of the side chains is at least this
  // (rad): the grouper's apex junctions test only the lines at the tip, and a chain can bend
  // away from them; the rendered cones' tips are 0.2-0.25 rad, and narrower "cones" are
  // mostly the two edges of one long band (a baseboard, a cylinder's side and its shadow).
  double min_apex_angle = 0.1;
  // Way 2: ... and at most this (rad; 86 degrees, sides at least 0.73 of the base width).
  // Flatter "tips" are mostly two pieces of one smooth curve meeting near its flat end (the
  // end of a filled ellipse made 12 cones in tests/engine/curved_shapes_test.cc).
  double max_apex_angle = 1.5;
  // Way 2: the base bulges by at least this much (px) -- a cone seen from above its base
  // plane; a straight base is any triangle of lines.
  double min_base_depth_px = 1.0;
  // Each option in its range (the message names it), e.g. for `gestalt detect --set`.
  Status Validate() const;
};

enum class ConeKind : uint8_t { kEllipseBase = 0, kDrawnBase = 1 };

class ConeStore {
 public:
  void Clear();
  void Reserve(std::size_t n);
  ConeId Append(ConeKind kind, Vec2 apex, const Ellipse& base, uint32_t ellipse, uint32_t side0,
                uint32_t side1, float base_support, float asymmetry, float sig);
  uint32_t Size() const { return static_cast<uint32_t>(sig_.size()); }
  ConeKind kind(ConeId c) const { return kind_[c.value]; }
  Vec2 apex(ConeId c) const { return apex_[c.value]; }
  const Ellipse& base(ConeId c) const { return base_[c.value]; }
  // The grouper's ellipse index of the base (kDrawnBase: ConeId::kInvalid).
  uint32_t ellipse(ConeId c) const { return ellipse_[c.value]; }
  uint32_t side(ConeId c, int k) const { return side_[k][c.value]; }  // original line ids
  float base_support(ConeId c) const { return base_support_[c.value]; }
  float asymmetry(ConeId c) const { return asymmetry_[c.value]; }
  float polarity(ConeId c) const { return polarity_[c.value]; }  // Polarity::consistency
  void set_polarity(ConeId c, float v) { polarity_[c.value] = v; }
  float sig(ConeId c) const { return sig_[c.value]; }
  ConeId masked_by(ConeId c) const { return masked_by_[c.value]; }
  bool masked(ConeId c) const { return masked_by_[c.value].valid(); }
  void set_masked_by(ConeId c, ConeId by) { masked_by_[c.value] = by; }
  // Convex hull of the apex and the base ellipse (32 points).
  std::vector<Vec2> Outline(ConeId c) const;
  std::vector<std::size_t> ColumnSizes() const;

 private:
  std::vector<ConeKind> kind_;
  std::vector<Vec2> apex_;
  std::vector<Ellipse> base_;
  std::vector<uint32_t> ellipse_;
  std::array<std::vector<uint32_t>, 2> side_;
  std::vector<float> base_support_, asymmetry_, polarity_, sig_;
  std::vector<ConeId> masked_by_;
};

class ConeFormer {
 public:
  // `gradient` (may be empty: no polarity test) must outlive the frame's use.
  void Prepare(const ConeOptions& options, const uint8_t* edges, int width, int height,
               const EdgeMapView& gradient);
  void Reserve(uint32_t cones);
  // New junctions; the cones they complete go to the store and their ids to `out` (cleared
  // first). `tip` is an apex or an L-junction: lines (pieces) with their ends at the tip.
  void OnEJunction(const LineGrouper& g, EJunctionId j, std::vector<ConeId>& out);
  void OnTip(const LineGrouper& g, Vec2 tip, uint32_t line0, int end0, uint32_t line1, int end1,
             std::vector<ConeId>& out);
  const ConeStore& cones() const { return store_; }

 private:
  // The reference's geometry check for base vertices v0, v1 and the apex: the asymmetry
  // |theta0 - theta1|, or a negative value when it fails.
  double Asymmetry(Vec2 v0, Vec2 v1, Vec2 apex) const;
  bool Known(uint32_t ellipse, uint32_t s0, uint32_t s1) const;
  void Mask();

  ConeOptions options_;
  const uint8_t* edges_ = nullptr;
  EdgeMapView gradient_;
  int width_ = 0, height_ = 0;
  ConeStore store_;
  std::vector<uint32_t> order_;
};

}  // namespace gestalt
