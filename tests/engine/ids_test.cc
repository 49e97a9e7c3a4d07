// Tests of the typed Gestalt ids (engine/ids.h): distinct types per Gestalt, explicit
// construction, an invalid default, ordering by index.
#include "engine/ids.h"

#include <gtest/gtest.h>

#include <concepts>
#include <type_traits>

namespace gestalt {
namespace {

// Ids are 32-bit values, so id columns cost what an index costs.
static_assert(sizeof(LineId) == sizeof(uint32_t));
static_assert(sizeof(SegmentId) == sizeof(uint32_t));
static_assert(std::is_trivially_copyable_v<LineId>);
// Ids of different Gestalt types do not mix, and a raw index never silently becomes an id.
static_assert(!std::is_same_v<LineId, SegmentId>);
static_assert(!std::is_convertible_v<LineId, SegmentId>);
static_assert(!std::is_constructible_v<SegmentId, LineId>);
static_assert(!std::is_assignable_v<SegmentId&, LineId>);
static_assert(!std::equality_comparable_with<LineId, SegmentId>);
static_assert(!std::is_convertible_v<uint32_t, LineId>);
static_assert(!std::is_convertible_v<LineId, uint32_t>);
static_assert(std::is_constructible_v<LineId, uint32_t>);

TEST(TypedId, DefaultIsInvalid) {
  constexpr LineId id;
  EXPECT_FALSE(id.valid());
  EXPECT_EQ(id.value, LineId::kInvalid);
}

TEST(TypedId, ExplicitIndexIsValid) {
  constexpr SegmentId id(0);
  EXPECT_TRUE(id.valid());
  EXPECT_EQ(id.value, 0u);
  EXPECT_TRUE(LineId(LineId::kInvalid - 1).valid());
}

TEST(TypedId, ComparesByIndex) {
  EXPECT_EQ(LineId(3), LineId(3));
  EXPECT_NE(LineId(3), LineId(4));
  EXPECT_LT(LineId(3), LineId(4));
  EXPECT_GT(LineId(), LineId(4));  // the invalid id sorts last
}

}  // namespace
}  // namespace gestalt
