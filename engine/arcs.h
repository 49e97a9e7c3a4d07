// ArcStore: the circular arcs of one frame as a struct of arrays with typed ids.
//
// An arc covers the edgels [first_edgel, last_edgel] (both included) of segment `segment`
// and is oriented by increasing polar angle around its centre (angles from +x toward +y,
// i.e. clockwise on screen): it starts at angle start_angle and sweeps span radians. When
// that orientation runs against the edgel order, `reversed` is set and the start point is the
// last edgel. Tangents are unit vectors along the orientation, from the fitted circle.
// Each arc also keeps the conic moments of its edgels (kernels/conic_fit.h), so that the
// ellipse of a group of arcs is fitted without revisiting their edgels.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/ids.h"
#include "kernels/conic_fit.h"

namespace gestalt {

struct ArcGeometry {
  float cx = 0, cy = 0, r = 0;
  float start_angle = 0, span = 0;  // radians; span in (0, 2 pi]
  float rms = 0;                    // root mean square distance of the edgels from the circle
  bool reversed = false;
  float sx = 0, sy = 0, ex = 0, ey = 0;      // start and end points (edgels)
  float stx = 0, sty = 0, etx = 0, ety = 0;  // unit tangents at start and end
};

class ArcStore {
 public:
  void Reserve(std::size_t capacity) {
    segment_.reserve(capacity);
    first_.reserve(capacity);
    last_.reserve(capacity);
    geometry_.reserve(capacity);
    moments_.reserve(capacity);
    significance_.reserve(capacity);
  }
  void Clear() {
    segment_.clear();
    first_.clear();
    last_.clear();
    geometry_.clear();
    moments_.clear();
    significance_.clear();
  }
  ArcId Append(SegmentId segment, uint32_t first_edgel, uint32_t last_edgel) {
    const ArcId id(Size());
    segment_.push_back(segment);
    first_.push_back(first_edgel);
    last_.push_back(last_edgel);
    geometry_.emplace_back();
    moments_.emplace_back();
    significance_.push_back(0.0f);
    return id;
  }
  uint32_t Size() const { return static_cast<uint32_t>(segment_.size()); }

  SegmentId segment(ArcId a) const { return segment_[a.value]; }
  uint32_t first_edgel(ArcId a) const { return first_[a.value]; }
  uint32_t last_edgel(ArcId a) const { return last_[a.value]; }
  uint32_t edgel_count(ArcId a) const { return last_[a.value] - first_[a.value] + 1; }
  const ArcGeometry& geometry(ArcId a) const { return geometry_[a.value]; }
  const ConicMoments& moments(ArcId a) const { return moments_[a.value]; }
  // Reference 2.4: sig = -N ln(p_ee), as for lines.
  float significance(ArcId a) const { return significance_[a.value]; }
  float length(ArcId a) const { return geometry_[a.value].r * geometry_[a.value].span; }

  // Written by the fit phase, one arc per call (disjoint ids may be set concurrently).
  void Set(ArcId a, const ArcGeometry& g, const ConicMoments& m, float significance) {
    geometry_[a.value] = g;
    moments_[a.value] = m;
    significance_[a.value] = significance;
  }

 private:
  std::vector<SegmentId> segment_;
  std::vector<uint32_t> first_, last_;
  std::vector<ArcGeometry> geometry_;
  std::vector<ConicMoments> moments_;
  std::vector<float> significance_;
};

}  // namespace gestalt
