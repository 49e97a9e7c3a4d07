// SearchLineIndex: finds, the moment a search line draws a pixel, every other search line that
// has drawn that pixel before -- the job of the reference's per-pixel vote image
// (vs3-algorithms.md 3.1-3.2), done with cache-friendly bitset bins.
//
//   image ──► occupancy: one bit per pixel (any search line drew it?), 38 KB at 640x480
//         └─► cells of 16 x 16 px ──► per cell, one bit per search line that has drawn a
//             pixel in the cell (words of uint64_t, contiguous for all cells), plus one
//             summary word per 64 words (bit w set when word w is non-zero)
//
// Drawing pixel p of search line i: if p's occupancy bit is clear, nobody drew p and there is
// nothing to test (most steps). Otherwise iterate the set bits of p's cell (std::countr_zero
// over the summary, then over the words), and for each candidate j apply the exact test "has
// j drawn p?" in closed form (kernels/bresenham.h: no pixel lists are stored). Then set p's
// occupancy bit and i's bit in the cell.
// Reports are the same as the vote image's for the same growth sequence (differential test
// in tests/engine/search_index_test.cc against tests/support/vote_image.h).
//
// Memory: cells x (ceil(N / 64) + ceil(N / 4096)) words for N search lines; Prepare() sizes it
// once per frame and a frame of the same size and no more search lines allocates nothing.
#pragma once

#include <bit>
#include <cstdint>
#include <vector>

#include "engine/search_lines.h"
#include "kernels/check.h"

namespace gestalt {

class SearchLineIndex {
 public:
  static constexpr int kCellShift = 4;  // 16 x 16 px cells: ~1200 cells at 640x480

  // Empties the index for an image of width x height and up to `capacity` search lines.
  void Prepare(int width, int height, uint32_t capacity);

  // Search line `id` draws pixel (x, y) (inside the image). Calls on_hit(j) for every search
  // line j != id of another owner that has drawn (x, y) and whose kind is admissible with
  // id's, in increasing order of j. Then records id in the pixel's cell.
  template <typename OnHit>
  void Draw(const SearchLineStore& lines, SearchLineId id, int32_t x, int32_t y, OnHit&& on_hit) {
    const std::size_t cell = Cell(x, y);
    uint64_t* words = bits_.data() + cell * words_per_cell_;
    uint64_t* summary = summary_.data() + cell * summary_per_cell_;
    const std::size_t pixel = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                              static_cast<std::size_t>(x);
    uint64_t& occupied = occupancy_[pixel >> 6];
    const uint64_t pixel_bit = uint64_t{1} << (pixel & 63);
    if ((occupied & pixel_bit) == 0) {
      occupied |= pixel_bit;
      Mark(words, summary, id);
      return;
    }
    const uint32_t owner = lines.owner(id);
    const OwnerType owner_type = lines.owner_type(id);
    const SearchKind kind = lines.kind(id);
    for (uint32_t s = 0; s < summary_per_cell_; ++s) {
      for (uint64_t sw = summary[s]; sw != 0; sw &= sw - 1) {
        const uint32_t w = s * 64 + static_cast<uint32_t>(std::countr_zero(sw));
        for (uint64_t bits = words[w]; bits != 0; bits &= bits - 1) {
          const SearchLineId j(w * 64 + static_cast<uint32_t>(std::countr_zero(bits)));
          if (lines.owner(j) == owner && lines.owner_type(j) == owner_type) continue;
          if (!Admissible(kind, lines.kind(j))) continue;
          if (lines.Occupies(j, x, y)) on_hit(j);
        }
      }
    }
    Mark(words, summary, id);
  }

  // Records id in the cell of (x, y) without looking for hits (a line's own edge E is drawn
  // whole at registration, reference 3.2).
  void Record(SearchLineId id, int32_t x, int32_t y) {
    const std::size_t pixel = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                              static_cast<std::size_t>(x);
    occupancy_[pixel >> 6] |= uint64_t{1} << (pixel & 63);
    const std::size_t cell = Cell(x, y);
    Mark(bits_.data() + cell * words_per_cell_, summary_.data() + cell * summary_per_cell_, id);
  }

  std::size_t MemoryBytes() const {
    return (bits_.capacity() + summary_.capacity() + occupancy_.capacity()) * sizeof(uint64_t);
  }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::size_t Cell(int32_t x, int32_t y) const {
    return static_cast<std::size_t>(y >> kCellShift) * cells_x_ +
           static_cast<std::size_t>(x >> kCellShift);
  }
  void Mark(uint64_t* words, uint64_t* summary, SearchLineId id) {
    GESTALT_CHECK(id.value < capacity_);
    const uint32_t w = id.value >> 6;
    words[w] |= uint64_t{1} << (id.value & 63);
    summary[w >> 6] |= uint64_t{1} << (w & 63);
  }

  int width_ = 0;
  int height_ = 0;
  std::size_t cells_x_ = 0;
  uint32_t capacity_ = 0;
  uint32_t words_per_cell_ = 0;
  uint32_t summary_per_cell_ = 0;
  std::vector<uint64_t> bits_;
  std::vector<uint64_t> summary_;
  std::vector<uint64_t> occupancy_;  // one bit per pixel, row-major
};

}  // namespace gestalt
