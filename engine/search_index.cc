#include "engine/search_index.h"

#include <algorithm>

namespace gestalt {

void SearchLineIndex::Prepare(int width, int height, uint32_t capacity) {
  GESTALT_CHECK(width >= 0 && height >= 0);
  // Only the bins handed out last frame are dirty (laid out with last frame's stride): clear
  // them; the pool keeps its size and capacity.
  const std::size_t dirty =
      std::min(overflow_pool_.size(), static_cast<std::size_t>(bins_used_) * BinWords());
  std::fill(overflow_pool_.begin(), overflow_pool_.begin() + static_cast<std::ptrdiff_t>(dirty),
            uint64_t{0});
  bins_used_ = 0;
  width_ = width;
  height_ = height;
  const std::size_t cell = std::size_t{1} << kCellShift;
  cells_x_ = (static_cast<std::size_t>(width) + cell - 1) >> kCellShift;
  const std::size_t cells_y = (static_cast<std::size_t>(height) + cell - 1) >> kCellShift;
  const std::size_t cells = cells_x_ * cells_y;
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  capacity_ = capacity;
  words_per_cell_ = std::max<uint32_t>(1, (capacity + 63) / 64);
  summary_per_cell_ = (words_per_cell_ + 63) / 64;
  overflows_ = 0;
  pixel_slots_.assign(pixels, 0);
  // Slots are read only below slot_count_, so they need no clearing.
  if (slot_.size() < cells * kSlotsPerCell) slot_.resize(cells * kSlotsPerCell);
  slot_count_.assign(cells, 0);
  last_cell_.assign(capacity, kNoCell);
  last_slot_.assign(capacity, -1);
  overflow_bin_.assign(cells, kNoBin);
  overflow_pixels_.assign((pixels + 63) / 64, 0);
}

void SearchLineIndex::Reserve(uint32_t search_lines, std::size_t overflow_words) {
  last_cell_.reserve(search_lines);
  last_slot_.reserve(search_lines);
  overflow_pool_.reserve(overflow_words);
}

}  // namespace gestalt
