// Copies of a LineStore's rows as plain values, for comparing the output of two runs, and small
// geometry helpers for checking lines against the true sides of drawn shapes.
#pragma once

#include <bit>
#include <cstdint>
#include <ostream>
#include <vector>

#include "engine/lines.h"

namespace gestalt::testing {

// One line with every column of the store.
struct LineRecord {
  float x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  float length = 0;
  float significance = 0;
  uint32_t segment = 0;
  uint32_t first_edgel = 0;
  uint32_t last_edgel = 0;
};

// Bit-identical: floats are compared by their bit patterns (so -0 != +0 and NaN == NaN).
inline bool operator==(const LineRecord& a, const LineRecord& b) {
  auto same = [](float u, float v) {
    return std::bit_cast<uint32_t>(u) == std::bit_cast<uint32_t>(v);
  };
  return same(a.x1, b.x1) && same(a.y1, b.y1) && same(a.x2, b.x2) && same(a.y2, b.y2) &&
         same(a.length, b.length) && same(a.significance, b.significance) &&
         a.segment == b.segment && a.first_edgel == b.first_edgel && a.last_edgel == b.last_edgel;
}

inline std::ostream& operator<<(std::ostream& os, const LineRecord& l) {
  return os << "(" << l.x1 << ", " << l.y1 << ") -> (" << l.x2 << ", " << l.y2 << ") len "
            << l.length << " sig " << l.significance << " seg " << l.segment << " edgels ["
            << l.first_edgel << ", " << l.last_edgel << "]";
}

inline std::vector<LineRecord> RecordsOf(const LineStore& lines) {
  std::vector<LineRecord> out;
  out.reserve(lines.Size());
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const LineId id(i);
    out.push_back({lines.x1(id), lines.y1(id), lines.x2(id), lines.y2(id), lines.length(id),
                   lines.significance(id), lines.segment(id).value, lines.first_edgel(id),
                   lines.last_edgel(id)});
  }
  return out;
}

}  // namespace gestalt::testing
