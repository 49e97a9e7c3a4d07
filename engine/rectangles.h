// Rectangles: closures with four (sharp) L-junction corners and parallel opposite sides, the
// faces of a cuboid in perspective (reference vs3-algorithms.md section 6, L1 variant).
//
// Every new closure is checked once: with exactly 4 L-junctions their points are the corners;
// with more, the 4 sharpest corners (smallest opening angles; quirk 7: L2's "largest" is a
// slip) must sum to 2 pi within max_angle_sum_error. The corners must make a convex polygon,
// and the parallelity P = 10 exp(-min D / 20 deg) * 10 exp(-max D / 20 deg) of the two pairs of
// opposite sides (D = deviation from anti-parallel) must exceed min_parallelity.
// sig = support * P, where support = 10 * (outline pixels covered by the closure's edgels) /
// (outline pixels). Decision: an edgel covers the outline pixel at or 4-next to it (L2's
// 5-pixel-wide outline), since fitted corners and sub-pixel edgels are rarely on one
// Bresenham pixel; each outline pixel counts once, so support stays in [0, 10].
// Masking (incremental, exact): rectangle i is masked by the strongest j with sig_j > sig_i
// whose centre lies within i's inner radius (centre to the nearest side midpoint).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/closures.h"
#include "engine/flat_hash.h"
#include "engine/geometry.h"
#include "engine/line_grouping.h"

namespace gestalt {

using RectangleId = TypedId<struct RectangleTag>;

struct RectangleOptions {
  // Reference L1: accept if P > 5 (P is at most 100).
  double min_parallelity = 5.0;
  // Angle scale of the parallelity (reference: 20 degrees).
  double parallelity_scale_deg = 20.0;
  // More than 4 L-junctions: |2 pi - sum of the 4 sharpest| <= this (reference L1: pi / 4).
  double max_angle_sum_error = 0.7853981633974483;
  // Smallest side (px): below it the support count has too few pixels to mean anything
  // (4 px is a 2 x 2 px face at 640 x 480).
  double min_side_px = 4.0;
  // Decision (the reference ranks but never rejects by support): a face whose outline is less
  // than 60 % covered by its own lines' edgels (support 6 of 10) is not one. Spanning
  // "rectangles" closed across objects by long tangent search lines, and curved caps, fall
  // below it. The value comes from a sweep on the playground development set (0, 4, 5, 6, 7;
  // docs/RESULTS.md), not from the test sets.
  double min_support = 6.0;
  // Decision: straight sides. A line of the closure at least side_line_fraction of its side's
  // length must run within max_side_angle of that side. An elliptical cap or a curved
  // silhouette approximated by line pieces, closed into four corners, fails; a face's edges
  // are single straight lines (cut corners are short and exempt).
  double max_side_angle = 0.17453292519943295;  // 10 deg
  double side_line_fraction = 0.25;
  // A rectangle whose 4 corners all lie within max(duplicate_min_px, duplicate_fraction *
  // shortest side) of an earlier one's is that face again (found through other pieces or
  // junctions of the same edges) and is not created: the first, found from the most often
  // grown lines, stands. 2 px is the corner error of fitted lines at 1 px deviation.
  double duplicate_fraction = 0.1;
  double duplicate_min_px = 2.0;
  // Decision (beyond the reference): a rectangle that another line crosses from one side to
  // the opposite one is two faces side by side, not one -- two boxes joined by collinear
  // edges, two floor tiles and their grout, a face with its shadow. It is kept (`crossed`)
  // but the cubes built on it are invalid. Crossing: a line of the frame within
  // crossing_max_angle of one pair of sides, over at least crossing_min_cover of the distance
  // between the other pair, at least crossing_margin of the width (and 3 px) away from the
  // sides it runs along, so that a box's own inner edges near a side (a thin top's front
  // edge, 0.1-0.2 of its silhouette's height) do not count. Values from the cubes of the
  // three synthetic sets at 35000 cycles, marked offline and then in the code
  // (docs/RESULTS.md, "Crossed rectangles").
  bool crossings = true;
  double crossing_min_cover = 0.45;
  double crossing_margin = 0.25;
  double crossing_max_angle = 0.3490658503988659;  // 20 deg
};

// Does the line from a to b cross the quadrilateral `quad` (corners in order) as
// RectangleOptions::crossings says?
bool CrossesRectangle(const std::array<Vec2, 4>& quad, Vec2 a, Vec2 b,
                      const RectangleOptions& options);

class RectangleStore {
 public:
  void Clear();  // keeps the columns' capacity
  void Reserve(std::size_t rectangles);
  RectangleId Append(ClosureId closure, const std::array<Vec2, 4>& corners,
                     const std::array<uint32_t, 4>& ljct, double parallelity, double support,
                     bool crossed = false);
  uint32_t Size() const { return static_cast<uint32_t>(closure_.size()); }
  ClosureId closure(RectangleId r) const { return closure_[r.value]; }
  Vec2 corner(RectangleId r, int k) const { return corners_[r.value][k]; }
  const std::array<Vec2, 4>& corners(RectangleId r) const { return corners_[r.value]; }
  uint32_t l_junction(RectangleId r, int k) const { return ljct_[r.value][k]; }
  float parallelity(RectangleId r) const { return parallelity_[r.value]; }
  float support(RectangleId r) const { return support_[r.value]; }
  float sig(RectangleId r) const { return sig_[r.value]; }
  // Another line crosses it (RectangleOptions::crossings): its cubes are invalid.
  bool crossed(RectangleId r) const { return crossed_[r.value] != 0; }
  Vec2 centre(RectangleId r) const { return centre_[r.value]; }
  float inner_radius(RectangleId r) const { return inner_radius_[r.value]; }
  RectangleId masked_by(RectangleId r) const { return RectangleId(masked_by_[r.value]); }
  bool masked(RectangleId r) const { return masked_by_[r.value] != RectangleId::kInvalid; }
  std::vector<std::size_t> ColumnSizes() const {
    return {closure_.size(),   corners_.size(), ljct_.size(),   parallelity_.size(),
            support_.size(),   sig_.size(),     centre_.size(), inner_radius_.size(),
            masked_by_.size(), crossed_.size()};
  }

 private:
  void MaskNew(uint32_t k);
  friend class RectangleFormer;
  std::vector<ClosureId> closure_;
  std::vector<std::array<Vec2, 4>> corners_;  // in closure order, positive shoelace area
  std::vector<std::array<uint32_t, 4>> ljct_;
  std::vector<float> parallelity_, support_, sig_;
  std::vector<Vec2> centre_;
  std::vector<float> inner_radius_;
  std::vector<uint32_t> masked_by_;
  std::vector<uint8_t> crossed_;
};

class RectangleFormer {
 public:
  void Prepare(int width, int height, const RectangleOptions& options);
  // Checks a new closure; appends a rectangle (and its id to `created`) if it is one.
  void OnClosure(const LineGrouper& g, const ClosureStore& closures, ClosureId c,
                 std::vector<RectangleId>& created);
  const RectangleStore& rectangles() const { return store_; }
  // Room for `rectangles` rectangles, `keys` corner sets tested for duplicates and closures
  // of `closure_lines` lines. Never shrinks.
  void Reserve(uint32_t rectangles, uint32_t keys, uint32_t closure_lines);
  // Corner sets tested for duplicates since Prepare().
  uint32_t keys() const { return static_cast<uint32_t>(seen_.Size()); }

 private:
  double Support(const LineGrouper& g, const ClosureStore& closures, ClosureId c,
                 const std::array<Vec2, 4>& corners);
  bool Duplicate(const std::array<Vec2, 4>& quad) const;
  bool Crossed(const LineGrouper& g, const std::array<Vec2, 4>& quad) const;
  struct Corner {
    Vec2 p;
    uint32_t id;
    double angle;
  };
  RectangleOptions options_;
  RectangleStore store_;
  int width_ = 0, height_ = 0;
  std::vector<uint32_t> mark_;  // per pixel: stamp of the outline being counted
  uint32_t stamp_ = 0;
  FlatHashMap64 seen_;  // sorted corner L-junction ids
  // Scratch of OnClosure(): the closure's L corners and their sharpness order.
  std::vector<Corner> corners_;
  std::vector<std::size_t> order_;
};

// Parallelity of a quadrilateral (reference 6): 10 e^(-min D/s) * 10 e^(-max D/s), D in deg.
double RectangleParallelity(const std::array<Vec2, 4>& corners, double scale_deg);

}  // namespace gestalt
