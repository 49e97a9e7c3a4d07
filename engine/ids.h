// Typed 32-bit ids for Gestalts: each Gestalt type has its own id type, so a LineId can never
// be passed where a SegmentId is meant. An id is the index of the Gestalt in its store.
#pragma once

#include <compare>
#include <cstdint>
#include <limits>

namespace gestalt {

template <typename Tag>
struct TypedId {
  static constexpr uint32_t kInvalid = std::numeric_limits<uint32_t>::max();
  uint32_t value = kInvalid;

  constexpr TypedId() = default;
  constexpr explicit TypedId(uint32_t v) : value(v) {}
  constexpr bool valid() const { return value != kInvalid; }
  constexpr auto operator<=>(const TypedId&) const = default;
};

using SegmentId = TypedId<struct SegmentTag>;
using LineId = TypedId<struct LineTag>;
using ArcId = TypedId<struct ArcTag>;
using EllipseId = TypedId<struct EllipseTag>;

}  // namespace gestalt
