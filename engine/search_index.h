// SearchLineIndex: finds, the moment a search line draws a pixel, every other search line that
// has drawn that pixel before -- the job of the reference's per-pixel vote image
// (vs3-algorithms.md 3.1-3.2), done with bitset bins.
//
//   image ──► cells of 8 x 8 px; each cell hands out up to 16 local slots, one per search
//   │         line that draws in it (slot -> search-line id and packed owner/kind, 16 x 8 bytes)
//   └──────► per pixel, one 16-bit word: bit s set when the line in slot s drew the pixel
//
// Drawing pixel p of search line i: the set bits of p's word (std::countr_zero) are exactly
// the lines that drew p -- no exact test, no pixel lists, one word per pixel. A straight digital
// line visits each cell in one run, so a line's slot in its current cell is cached per line and
// a new cell means a new slot. A cell crossed by more than 16 lines sends the rest to its
// overflow bin: a bitset over search-line ids (uint64_t words, one summary word per 64), whose
// candidates get the exact closed-form test "has j drawn p?" (kernels/bresenham.h), behind a
// one-bit-per-pixel "an overflow line drew here" map. Bins are handed out from one pool only
// to cells that overflow, so memory follows the crowding, not the image size. Reports are the same
// as the vote image's for the same growth sequence (differential test:
// tests/engine/search_index_test.cc).
//
// Memory at 640x480: 0.6 MB of pixel words, 0.6 MB of slot tables, plus ids / 8 bytes per
// overflowing cell. Speed against the vote image: docs/RESULTS.md.
// Prepare() sizes it once per frame; a frame of the same size whose search lines and overflow
// bins fit the room earlier frames or Reserve() left allocates nothing.
#pragma once

#include <bit>
#include <cstdint>
#include <vector>

#include "engine/search_lines.h"
#include "kernels/check.h"

namespace gestalt {

class SearchLineIndex {
 public:
  static constexpr int kCellShift = 3;  // 8 x 8 px cells: 4800 cells at 640x480
  static constexpr int kSlotsPerCell = 16;
  using SlotWord = uint16_t;

  // Empties the index for an image of width x height and up to `capacity` search lines.
  void Prepare(int width, int height, uint32_t capacity);
  // Room for up to `search_lines` search lines and `overflow_words` words of overflow bins,
  // so that a frame within both allocates nothing here beyond the per-pixel and per-cell
  // buffers (those are sized by the image, at the first Prepare() of that size). Never
  // shrinks.
  void Reserve(uint32_t search_lines, std::size_t overflow_words);
  // Words of the overflow bins handed out since Prepare(): one bin per cell whose slots
  // overflowed, of one bit per search line plus a summary bit per 64.
  std::size_t overflow_words() const { return static_cast<std::size_t>(bins_used_) * BinWords(); }

  // Search line `id` draws pixel (x, y) (inside the image; each line draws a pixel once).
  // Calls on_hit(j) for every search line j of another owner that has drawn (x, y) and whose
  // kind is admissible with id's (in no particular order), then records id at the pixel.
  template <typename OnHit>
  void Draw(const SearchLineStore& lines, SearchLineId id, int32_t x, int32_t y, OnHit&& on_hit) {
    const std::size_t cell = Cell(x, y);
    const std::size_t pixel = Pixel(x, y);
    const int slot = SlotOf(lines, id, cell);
    SlotWord& word = pixel_slots_[pixel];
    const uint64_t overflow_bit = uint64_t{1} << (pixel & 63);
    const bool overflow_here = (overflow_pixels_[pixel >> 6] & overflow_bit) != 0;
    if (word != 0 || overflow_here) {
      // Another owner's line of an admissible kind, read from the packed key alone.
      const uint32_t key = Key(lines, id);
      const uint32_t admissible = kAdmissibleMask[key & kKindMask];
      const auto consider = [&](uint32_t key_j) {
        return (key_j >> kKindBits) != (key >> kKindBits) &&
               ((admissible >> (key_j & kKindMask)) & 1u) != 0;
      };
      const Slot* slots = slot_.data() + cell * kSlotsPerCell;
      for (uint32_t bits = word; bits != 0; bits &= bits - 1) {
        const Slot& s = slots[std::countr_zero(bits)];
        if (consider(s.key)) on_hit(SearchLineId(s.id));
      }
      if (overflow_here) {
        const uint64_t* words = OverflowBin(cell);
        const uint64_t* summary = words + words_per_cell_;
        for (uint32_t s = 0; s < summary_per_cell_; ++s) {
          for (uint64_t sw = summary[s]; sw != 0; sw &= sw - 1) {
            const uint32_t w = s * 64 + static_cast<uint32_t>(std::countr_zero(sw));
            for (uint64_t b = words[w]; b != 0; b &= b - 1) {
              const SearchLineId j(w * 64 + static_cast<uint32_t>(std::countr_zero(b)));
              if (consider(Key(lines, j)) && lines.Occupies(j, x, y)) on_hit(j);
            }
          }
        }
      }
    }
    Set(pixel, slot);
  }

  // Records id at (x, y) without looking for hits (a line's own edge E is drawn whole at
  // registration, reference 3.2).
  void Record(const SearchLineStore& lines, SearchLineId id, int32_t x, int32_t y) {
    const std::size_t cell = Cell(x, y);
    Set(Pixel(x, y), SlotOf(lines, id, cell));
  }

  std::size_t MemoryBytes() const {
    return pixel_slots_.capacity() * sizeof(SlotWord) +
           (overflow_pool_.capacity() + overflow_pixels_.capacity()) * sizeof(uint64_t) +
           slot_.capacity() * sizeof(Slot) +
           (last_cell_.capacity() + overflow_bin_.capacity()) * sizeof(uint32_t) +
           (slot_count_.capacity() + last_slot_.capacity()) * sizeof(int8_t);
  }
  // Lines that found their cell full (their cells use the slower overflow bin).
  uint64_t overflows() const { return overflows_; }

 private:
  static constexpr uint32_t kNoCell = 0xFFFFFFFFu;
  static constexpr uint32_t kNoBin = 0xFFFFFFFFu;
  // A slot keeps its line's owner and kind packed beside the id, so that sorting out the
  // lines of a pixel reads only the cell's slot table: key = (owner << 5) | (type << 4) | kind.
  static constexpr uint32_t kKindBits = 4;
  static constexpr uint32_t kKindMask = (1u << kKindBits) - 1;
  static constexpr uint32_t kMaxOwner = (1u << (32 - kKindBits - 1)) - 1;
  static_assert(static_cast<uint32_t>(SearchKind::kEllipseInnerRight) <= kKindMask,
                "every search kind fits the key's kind bits (and kAdmissibleMask)");
  struct Slot {
    uint32_t id;
    uint32_t key;
  };
  static uint32_t Key(const SearchLineStore& lines, SearchLineId id) {
    return (lines.owner(id) << (kKindBits + 1)) |
           (static_cast<uint32_t>(lines.owner_type(id)) << kKindBits) |
           static_cast<uint32_t>(lines.kind(id));
  }

  // A bin: words_per_cell_ id words, then summary_per_cell_ summary words.
  std::size_t BinWords() const { return words_per_cell_ + summary_per_cell_; }
  uint64_t* OverflowBin(std::size_t cell) {
    return overflow_pool_.data() + static_cast<std::size_t>(overflow_bin_[cell]) * BinWords();
  }

  std::size_t Cell(int32_t x, int32_t y) const {
    return static_cast<std::size_t>(y >> kCellShift) * cells_x_ +
           static_cast<std::size_t>(x >> kCellShift);
  }
  std::size_t Pixel(int32_t x, int32_t y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(x);
  }
  // The line's slot in `cell` (-1: the cell is full, the line goes to the overflow bin).
  int SlotOf(const SearchLineStore& lines, SearchLineId id, std::size_t cell) {
    GESTALT_CHECK(id.value < capacity_);
    if (last_cell_[id.value] == cell) return last_slot_[id.value];
    int slot = -1;
    if (slot_count_[cell] < kSlotsPerCell) {
      slot = slot_count_[cell]++;
      GESTALT_CHECK(lines.owner(id) <= kMaxOwner);
      slot_[cell * kSlotsPerCell + static_cast<std::size_t>(slot)] = {id.value, Key(lines, id)};
    } else {
      ++overflows_;
      if (overflow_bin_[cell] == kNoBin) {
        // A fresh bin from the pool (zeroed: Prepare() clears every bin handed out before).
        overflow_bin_[cell] = bins_used_++;
        const std::size_t need = static_cast<std::size_t>(bins_used_) * BinWords();
        if (overflow_pool_.size() < need) overflow_pool_.resize(need, 0);
      }
      uint64_t* words = OverflowBin(cell);
      const uint32_t w = id.value >> 6;
      words[w] |= uint64_t{1} << (id.value & 63);
      words[words_per_cell_ + (w >> 6)] |= uint64_t{1} << (w & 63);
    }
    last_cell_[id.value] = static_cast<uint32_t>(cell);
    last_slot_[id.value] = static_cast<int8_t>(slot);
    return slot;
  }
  // Marks the pixel as drawn by the line in `slot` (or by an overflow line, slot < 0).
  void Set(std::size_t pixel, int slot) {
    if (slot >= 0) {
      pixel_slots_[pixel] = static_cast<SlotWord>(pixel_slots_[pixel] | (1u << slot));
    } else {
      overflow_pixels_[pixel >> 6] |= uint64_t{1} << (pixel & 63);
    }
  }

  int width_ = 0;
  int height_ = 0;
  std::size_t cells_x_ = 0;
  uint32_t capacity_ = 0;
  uint32_t words_per_cell_ = 0;
  uint32_t summary_per_cell_ = 0;
  uint64_t overflows_ = 0;
  std::vector<SlotWord> pixel_slots_;    // per pixel: slots of the lines that drew it
  std::vector<Slot> slot_;               // per cell: kSlotsPerCell search lines (id, key)
  std::vector<int8_t> slot_count_;       // per cell: slots handed out (<= 64)
  std::vector<uint32_t> last_cell_;      // per search line: the cell of its last pixel
  std::vector<int8_t> last_slot_;        // per search line: its slot there (-1: overflow)
  std::vector<uint32_t> overflow_bin_;   // per cell: its overflow bin, or kNoBin
  std::vector<uint64_t> overflow_pool_;  // the bins handed out, back to back
  uint32_t bins_used_ = 0;
  std::vector<uint64_t> overflow_pixels_;  // one bit per pixel: an overflow line drew it
};

}  // namespace gestalt
