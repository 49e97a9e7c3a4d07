// SearchLineStore: the growing search lines of one frame, as a struct of arrays.
//
// Each line Gestalt registers 7 search lines (reference vs3-algorithms.md 3.1, 3.3): its own
// edge E (drawn whole at registration) and six that grow one dense-Bresenham step at a time:
// the tangents at START and END (continuing the line outwards) and the normals to the left and
// right at each end. Ellipses will register their four (outer / inner at each vertex): the
// kinds and the owner column are ready for them, so adding them is a registration.
//
// Hot columns (read every growth step: geometry, pixels drawn, limit) are apart from the cold
// ones (owner, kind). "Left" is the side of the normal (-dy, dx) of the line's direction, the
// reference's convention (in image coordinates, y down, that is to the right of travel).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ids.h"
#include "kernels/bresenham.h"

namespace gestalt {

using SearchLineId = TypedId<struct SearchLineTag>;

enum class SearchKind : uint8_t {
  kEdge = 0,          // E: the line itself
  kTangentStart,      // TS: from START along -dir
  kTangentEnd,        // TE: from END along +dir
  kNormalLeftStart,   // NLS
  kNormalLeftEnd,     // NLE
  kNormalRightStart,  // NRS
  kNormalRightEnd,    // NRE
  kEllipseOuterLeft,  // ellipse search lines (registered by the ellipse stage)
  kEllipseOuterRight,
  kEllipseInnerLeft,
  kEllipseInnerRight,
};
inline constexpr int kSearchKinds = 11;
// Search lines per line Gestalt, registered consecutively in SearchKind order.
inline constexpr int kSearchLinesPerLine = 7;

// Which end of a line a search kind belongs to (0 = START, 1 = END), as the reference's
// "code & 1" rule.
inline int EndOf(SearchKind k) {
  switch (k) {
    case SearchKind::kTangentEnd:
    case SearchKind::kNormalLeftEnd:
    case SearchKind::kNormalRightEnd:
      return 1;
    default:
      return 0;
  }
}
constexpr bool IsTangent(SearchKind k) {
  return k == SearchKind::kTangentStart || k == SearchKind::kTangentEnd;
}
inline bool IsNormal(SearchKind k) {
  return k >= SearchKind::kNormalLeftStart && k <= SearchKind::kNormalRightEnd;
}

enum class OwnerType : uint8_t { kLine = 0, kEllipse = 1 };

// Reference 3.2, L1 admissibility: which pairs of search kinds may form a junction.
// E-TS/TE (T-junction), TS/TE-TS/TE and TS/TE-normals (L or collinearity); the ellipse pairs
// are E-junctions (not formed yet). Normal-normal, E-normal, E-E are not admissible.
constexpr bool Admissible(SearchKind a, SearchKind b) {
  const auto is_ellipse = [](SearchKind k) { return k >= SearchKind::kEllipseOuterLeft; };
  // A tangent meets an edge (T), a tangent or a normal (L / collinearity), or an ellipse line
  // (E-junction). Neither a tangent: only an edge with an ellipse line (E-junction) remains.
  if (IsTangent(a) || IsTangent(b)) return true;
  return (a == SearchKind::kEdge && is_ellipse(b)) || (b == SearchKind::kEdge && is_ellipse(a));
}
// Admissible as bit masks: bit b of kAdmissibleMask[a] is Admissible(a, b) (kinds < 16).
inline constexpr auto kAdmissibleMask = [] {
  std::array<uint16_t, 16> m{};
  for (int a = 0; a <= static_cast<int>(SearchKind::kEllipseInnerRight); ++a) {
    for (int b = 0; b <= static_cast<int>(SearchKind::kEllipseInnerRight); ++b) {
      if (Admissible(static_cast<SearchKind>(a), static_cast<SearchKind>(b))) {
        m[static_cast<std::size_t>(a)] =
            static_cast<uint16_t>(m[static_cast<std::size_t>(a)] | (1u << b));
      }
    }
  }
  return m;
}();

class SearchLineStore {
 public:
  void Reserve(std::size_t capacity);
  void Clear();

  // Appends a search line from pixel (x0, y0) along (dx, dy), at most `limit` major steps
  // (clipped at the image border by the grower). `drawn` starts at 0.
  SearchLineId Append(OwnerType owner_type, uint32_t owner, SearchKind kind, DenseLine line,
                      int32_t limit);

  uint32_t Size() const { return static_cast<uint32_t>(line_.size()); }

  // Hot.
  const DenseLine& line(SearchLineId id) const { return line_[id.value]; }
  int32_t drawn(SearchLineId id) const { return drawn_[id.value]; }
  int32_t limit(SearchLineId id) const { return limit_[id.value]; }
  bool CanGrow(SearchLineId id) const { return drawn_[id.value] < limit_[id.value]; }
  void set_drawn(SearchLineId id, int32_t d) { drawn_[id.value] = d; }
  void set_limit(SearchLineId id, int32_t l) { limit_[id.value] = l; }
  bool Occupies(SearchLineId id, int32_t x, int32_t y) const {
    return line_[id.value].Occupies(x, y, drawn_[id.value]);
  }

  // Cold.
  OwnerType owner_type(SearchLineId id) const { return owner_type_[id.value]; }
  uint32_t owner(SearchLineId id) const { return owner_[id.value]; }
  SearchKind kind(SearchLineId id) const { return kind_[id.value]; }

  std::vector<std::size_t> ColumnSizes() const;

 private:
  std::vector<DenseLine> line_;
  std::vector<int32_t> drawn_;
  std::vector<int32_t> limit_;
  std::vector<OwnerType> owner_type_;
  std::vector<uint32_t> owner_;
  std::vector<SearchKind> kind_;
};

}  // namespace gestalt
