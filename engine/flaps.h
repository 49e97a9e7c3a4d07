// Flaps: two rectangles that share an edge without lying one inside the other -- two faces of
// a cuboid (reference vs3-algorithms.md section 7).
//
// A new rectangle R is paired with every earlier one R': a line their closures share must be
// traversed in opposite senses by the two (same sense = superposed). Decision: the reference
// demands a shared line; we also accept rectangles that share none but lie on opposite sides
// of their common edge -- T-junction splits and broken edges often give the two faces
// different pieces of one edge. Corners: of the 4 x 4
// corner distances the closest pair and then the closest remaining pair are the inner corners
// (merged to their means), the other two of each rectangle are outer; meanGap = the mean of
// the two inner distances. Decision: the two inner corners must be neighbours in each
// rectangle (else the rectangles share no edge, only corners). sig = sig R + sig R' -
// gap_penalty * meanGap, at least 0 (decision: below min_sig_fraction of the two rectangles'
// sig, no flap). Masking (incremental, exact): flap i is masked by the
// strongest j with sig_j > sig_i whose two rectangle centres lie within i's matching
// rectangle radii (centre to the shared edge's midpoint), either pairing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/closures.h"
#include "engine/geometry.h"
#include "engine/rectangles.h"

namespace gestalt {

using FlapId = TypedId<struct FlapTag>;

struct FlapOptions {
  // sig penalty per pixel of mean corner gap (reference: 5).
  double gap_penalty = 5.0;
  // Inner corners further apart than this fraction of the shared edge are not one edge's
  // ends (faces of one cuboid meet; a third of the edge allows for fitted-corner error).
  double max_gap_fraction = 0.34;
  // Decision: the edges the two faces send off from an end of the common edge must bend by
  // at least this much (rad) -- two faces of one cuboid meet at an angle; two side-by-side
  // coplanar panels (floor tiles, the fronts of two boxes in a row) continue each other
  // straight, within the few degrees of fitted-line noise. 5 deg, from a sweep (0, 3, 5, 10,
  // 20 deg; docs/RESULTS.md): more also drops front-and-top views from low cameras, where
  // the two edges are nearly opposite.
  double min_bend = 0.08726646259971647;  // 5 deg
  // Decision (beyond the reference, which keeps such a flap at sig 0): two faces that meet
  // at an edge have coincident inner corners; a flap whose gap penalty takes more than
  // (1 - min_sig_fraction) of its two rectangles' sig is not formed. The true two-face cubes
  // of the three synthetic sets keep 0.84 or more; clutter's false ones on big, weakly
  // supported floor rectangles keep 0-0.7. At 35000 cycles (docs/RESULTS.md, "Flap gaps"):
  // clutter 32 / 68 -> 32 / 51 true / false cubes, the playground sets and the HOPE photos
  // unchanged; 0.9 would cost 3 true clutter cubes. 0: the reference.
  double min_sig_fraction = 0.75;
  // Decision: the one exception to min_bend (TopSeenFromItsHeight). A horizontal face seen
  // from about its own height is a thin strip along the horizon: its sides, receding
  // towards the camera's vanishing point, continue the upright face's sides below it nearly
  // straight (playground-seq's face-on teal box). A flap passes without a bend when one
  // face's depth (inner to outer corners) is under thin_face_fraction of the other's and of
  // the common edge (a top face whose depth is 0.3 of the front's is seen from about 17 deg
  // above its plane, tan 17 deg = 0.3), the common edge lies within upright_tolerance of the
  // image's horizontal, the thin face lies above it and the other face's sides run down
  // within upright_tolerance of the vertical -- an upright camera and an upright box, which
  // tells it from a floor's far, foreshortened tiles, whose sides recede as well. 20 deg: the
  // rectangles' parallelity scale. At 35000 cycles (docs/RESULTS.md, "Thin tops"):
  // playground-seq 347 / 12 -> 361 / 12 true / false cubes, playground 64 / 5 -> 66 / 5,
  // clutter 32 / 51 -> 33 / 56. 0: off.
  double thin_face_fraction = 0.3;
  double upright_tolerance = 0.3490658503988659;  // 20 deg
  // Decision: a thin top found inside a larger rectangle (NestedThinTop). Seen from about its
  // height, a box's silhouette is its front face and its thin top together, one rectangle
  // around the front's: the two share the bottom corners, the front's sides run straight
  // on (within min_bend) into the larger one's, and the strip between the front's top side
  // and the larger one's is the top face. When its sides are a few pixels long, no line is
  // fitted to them and the top has no closure of its own; the larger rectangle's closure
  // holds its far edge and sides. Such a pair makes a flap of the front and the strip when
  // TopSeenFromItsHeight holds for it. false: off.
  bool nested_tops = true;
};

// Corner layout of a flap: inner[0], inner[1] are the merged ends of the shared edge;
// outer[r][k] is rectangle r's outer corner next to inner[k].
struct FlapGeometry {
  std::array<Vec2, 2> inner;
  std::array<std::array<Vec2, 2>, 2> outer;
};

// How deep face r of a flap is: the mean distance of its outer corners from the inner ones.
inline double FaceDepth(const FlapGeometry& geo, int r) {
  return (Distance(geo.outer[r][0], geo.inner[0]) + Distance(geo.outer[r][1], geo.inner[1])) / 2;
}

// Is the flap of `geo` a thin top face above an upright one, seen from about the top's
// height (FlapOptions::thin_face_fraction)?
bool TopSeenFromItsHeight(const FlapGeometry& geo, const FlapOptions& options);

// Is `inner` a face inside `outer` with a thin strip of `outer` on top of it
// (FlapOptions::nested_tops)? Then `geo` is the flap of the face (outer[0]) and the strip
// (outer[1]) and `mean_gap` the mean distance of the two rectangles' shared corners.
bool NestedThinTop(const std::array<Vec2, 4>& inner, const std::array<Vec2, 4>& outer,
                   const FlapOptions& options, FlapGeometry& geo, double& mean_gap);

class FlapStore {
 public:
  void Clear();  // keeps the columns' capacity
  void Reserve(std::size_t flaps);
  // bent: the faces' edges bend at the common edge (FlapOptions::min_bend); false for a thin
  // top seen from its height (TopSeenFromItsHeight, NestedThinTop).
  FlapId Append(RectangleId a, RectangleId b, const FlapGeometry& geo, double mean_gap, double sig,
                bool bent, const RectangleStore& rects);
  uint32_t Size() const { return static_cast<uint32_t>(rect_.size()); }
  RectangleId rectangle(FlapId f, int k) const { return rect_[f.value][k]; }
  const FlapGeometry& geometry(FlapId f) const { return geo_[f.value]; }
  float mean_gap(FlapId f) const { return mean_gap_[f.value]; }
  float sig(FlapId f) const { return sig_[f.value]; }
  bool bent(FlapId f) const { return bent_[f.value] != 0; }
  // One of its rectangles is crossed by another line (RectangleStore::crossed).
  bool crossed(FlapId f) const { return crossed_[f.value] != 0; }
  FlapId masked_by(FlapId f) const { return FlapId(masked_by_[f.value]); }
  bool masked(FlapId f) const { return masked_by_[f.value] != FlapId::kInvalid; }
  // The flap's outline: convex hull of its 6 corners.
  std::vector<Vec2> Outline(FlapId f) const;
  std::vector<std::size_t> ColumnSizes() const {
    return {rect_.size(),        geo_.size(),       mean_gap_.size(),
            sig_.size(),         bent_.size(),      rect_centre_.size(),
            rect_radius_.size(), masked_by_.size(), crossed_.size()};
  }

 private:
  void MaskNew(uint32_t k);
  std::vector<std::array<RectangleId, 2>> rect_;
  std::vector<FlapGeometry> geo_;
  std::vector<float> mean_gap_, sig_;
  std::vector<uint8_t> bent_, crossed_;
  std::vector<std::array<Vec2, 2>> rect_centre_;
  std::vector<std::array<float, 2>> rect_radius_;
  std::vector<uint32_t> masked_by_;
};

class FlapFormer {
 public:
  void Prepare(const FlapOptions& options);
  void OnRectangle(const ClosureStore& closures, const RectangleStore& rects, RectangleId r,
                   std::vector<FlapId>& created);
  const FlapStore& flaps() const { return store_; }
  void Reserve(uint32_t flaps) { store_.Reserve(flaps); }

 private:
  FlapOptions options_;
  FlapStore store_;
};

}  // namespace gestalt
