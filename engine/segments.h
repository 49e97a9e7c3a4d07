// EdgeSegmentStore: the edge segments of one frame (ordered chains of sub-pixel edgels), as a
// struct of arrays. Edgels of all segments are stored back to back; segment s owns the edgel
// index range [Begin(s), End(s)). Reserve() once per frame size; Clear() keeps the capacity,
// so a steady stream of frames of one size allocates nothing here.
#pragma once

#include <cstdint>
#include <span>

#include "engine/ids.h"
#include "kernels/check.h"
#include "kernels/edges.h"

namespace gestalt {

class EdgeSegmentStore {
 public:
  // Worst case for an image of `pixels` pixels: every pixel an edgel, chains of >= 3 edgels.
  void Reserve(std::size_t pixels) { chains_.Reserve(pixels, pixels / 3 + 1); }
  void Clear() { chains_.Clear(); }

  uint32_t Size() const { return static_cast<uint32_t>(chains_.ChainCount()); }
  uint32_t EdgelCount() const { return static_cast<uint32_t>(chains_.x.size()); }
  uint32_t Begin(SegmentId s) const { return static_cast<uint32_t>(chains_.ChainBegin(s.value)); }
  uint32_t End(SegmentId s) const { return chains_.chain_end[s.value]; }
  uint32_t EdgelCount(SegmentId s) const { return End(s) - Begin(s); }

  // Edgel columns (all segments).
  std::span<const float> x() const { return chains_.x; }
  std::span<const float> y() const { return chains_.y; }
  std::span<const float> x(SegmentId s) const { return x().subspan(Begin(s), EdgelCount(s)); }
  std::span<const float> y(SegmentId s) const { return y().subspan(Begin(s), EdgelCount(s)); }

  // The linking kernel writes here directly (kernels/edges.h).
  EdgelChains& chains() { return chains_; }
  const EdgelChains& chains() const { return chains_; }

 private:
  EdgelChains chains_;
};

}  // namespace gestalt
