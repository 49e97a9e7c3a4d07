// LineStore: the straight lines of one frame as a struct of arrays with typed ids.
//
// Geometry is in pixel coordinates (kernels/image_view.h). A line runs from its start point
// (x1, y1) to its end point (x2, y2); its edgels are [first_edgel, last_edgel] (both included)
// of the frame's EdgeSegmentStore, inside segment `segment`. All columns have one size
// (asserted in the tests). Hot geometry columns are separate from the bookkeeping ones.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/ids.h"

namespace gestalt {

class LineStore {
 public:
  void Reserve(std::size_t capacity);
  void Clear();
  // Keeps only the lines for which keep[i] is true, in order (ids are reassigned densely).
  void Compact(const std::vector<uint8_t>& keep);
  LineId Append(SegmentId segment, uint32_t first_edgel, uint32_t last_edgel);
  // Sets the geometry of line `id` (length and direction are derived here).
  void SetGeometry(LineId id, float x1, float y1, float x2, float y2);

  uint32_t Size() const { return static_cast<uint32_t>(x1_.size()); }

  float x1(LineId i) const { return x1_[i.value]; }
  float y1(LineId i) const { return y1_[i.value]; }
  float x2(LineId i) const { return x2_[i.value]; }
  float y2(LineId i) const { return y2_[i.value]; }
  float length(LineId i) const { return length_[i.value]; }
  float significance(LineId i) const { return significance_[i.value]; }
  SegmentId segment(LineId i) const { return segment_[i.value]; }
  uint32_t first_edgel(LineId i) const { return first_edgel_[i.value]; }
  uint32_t last_edgel(LineId i) const { return last_edgel_[i.value]; }
  uint32_t edgel_count(LineId i) const { return last_edgel_[i.value] - first_edgel_[i.value] + 1; }
  void set_significance(LineId i, float s) { significance_[i.value] = s; }
  // Shortens a line to end at `edgel` (a split); the caller refits its geometry.
  void SetLastEdgel(LineId i, uint32_t edgel) { last_edgel_[i.value] = edgel; }

  // Column sizes, for invariant checks.
  std::vector<std::size_t> ColumnSizes() const;

 private:
  // Hot: geometry.
  std::vector<float> x1_, y1_, x2_, y2_, length_;
  // Cold: provenance and ranking.
  std::vector<float> significance_;
  std::vector<SegmentId> segment_;
  std::vector<uint32_t> first_edgel_, last_edgel_;
};

}  // namespace gestalt
