#include "engine/lines.h"

#include "kernels/check.h"
#include "kernels/fast_math.h"

namespace gestalt {

void LineStore::Reserve(std::size_t capacity) {
  for (auto* c : {&x1_, &y1_, &x2_, &y2_, &length_, &significance_}) c->reserve(capacity);
  segment_.reserve(capacity);
  first_edgel_.reserve(capacity);
  last_edgel_.reserve(capacity);
}

void LineStore::Clear() {
  for (auto* c : {&x1_, &y1_, &x2_, &y2_, &length_, &significance_}) c->clear();
  segment_.clear();
  first_edgel_.clear();
  last_edgel_.clear();
}

LineId LineStore::Append(SegmentId segment, uint32_t first_edgel, uint32_t last_edgel) {
  GESTALT_CHECK(last_edgel >= first_edgel);
  const LineId id(Size());
  for (auto* c : {&x1_, &y1_, &x2_, &y2_, &length_, &significance_}) c->push_back(0.0f);
  segment_.push_back(segment);
  first_edgel_.push_back(first_edgel);
  last_edgel_.push_back(last_edgel);
  return id;
}

void LineStore::SetGeometry(LineId id, float x1, float y1, float x2, float y2) {
  const uint32_t i = id.value;
  x1_[i] = x1;
  y1_[i] = y1;
  x2_[i] = x2;
  y2_[i] = y2;
  length_[i] = Hypot(x2 - x1, y2 - y1);
}

namespace {
template <typename T>
void CompactColumn(std::vector<T>& column, const std::vector<uint8_t>& keep) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < column.size(); ++i) {
    if (keep[i]) column[out++] = column[i];
  }
  column.resize(out);
}
}  // namespace

void LineStore::Compact(const std::vector<uint8_t>& keep) {
  GESTALT_CHECK(keep.size() >= Size());
  for (auto* c : {&x1_, &y1_, &x2_, &y2_, &length_, &significance_}) CompactColumn(*c, keep);
  CompactColumn(segment_, keep);
  CompactColumn(first_edgel_, keep);
  CompactColumn(last_edgel_, keep);
}

std::vector<std::size_t> LineStore::ColumnSizes() const {
  return {x1_.size(),      y1_.size(),          x2_.size(),
          y2_.size(),      length_.size(),      significance_.size(),
          segment_.size(), first_edgel_.size(), last_edgel_.size()};
}

}  // namespace gestalt
