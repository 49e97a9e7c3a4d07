// VoteImage: the plain reference for SearchLineIndex -- the original system's per-pixel vote
// image (vs3-algorithms.md 3.1-3.2), kept only for differential tests and benchmarks.
//
// One list head per pixel; each list holds the ids of the search lines that drew the pixel,
// as singly linked elements from one pool (sized 2 x W x H as in the reference, but growing
// instead of dropping votes on overflow, quirk 9). Drawing pixel p of search line i reports
// every element of p's list whose owner differs from i's and whose kind is admissible with
// i's, then appends i.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/search_lines.h"

namespace gestalt::testing {

class VoteImage {
 public:
  void Prepare(int width, int height) {
    width_ = width;
    head_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), kNone);
    elems_.clear();
    elems_.reserve(2 * head_.size());
  }

  // Same contract as SearchLineIndex::Draw, except that hits come in list order (most recent
  // first), not id order.
  template <typename OnHit>
  void Draw(const SearchLineStore& lines, SearchLineId id, int32_t x, int32_t y, OnHit&& on_hit) {
    const std::size_t p = static_cast<std::size_t>(y) * width_ + static_cast<std::size_t>(x);
    for (uint32_t e = head_[p]; e != kNone; e = elems_[e].next) {
      const SearchLineId j(elems_[e].id);
      if (lines.owner(j) == lines.owner(id) && lines.owner_type(j) == lines.owner_type(id)) {
        continue;
      }
      if (Admissible(lines.kind(id), lines.kind(j))) on_hit(j);
    }
    Record(lines, id, x, y);
  }

  void Record(const SearchLineStore&, SearchLineId id, int32_t x, int32_t y) {
    const std::size_t p = static_cast<std::size_t>(y) * width_ + static_cast<std::size_t>(x);
    elems_.push_back({id.value, head_[p]});
    head_[p] = static_cast<uint32_t>(elems_.size() - 1);
  }

  std::size_t MemoryBytes() const {
    return head_.capacity() * sizeof(uint32_t) + elems_.capacity() * sizeof(Elem);
  }

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  struct Elem {
    uint32_t id;
    uint32_t next;
  };
  int width_ = 0;
  std::vector<uint32_t> head_;
  std::vector<Elem> elems_;
};

}  // namespace gestalt::testing
