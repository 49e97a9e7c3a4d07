// Tests of LineStore (engine/lines.h): every column keeps one size through Append, Compact and
// Clear; ids are dense and reassigned in order by Compact; derived geometry.
#include "engine/lines.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gestalt {
namespace {

using ::testing::Each;

// Every column has Size() entries.
void ExpectColumnsInSync(const LineStore& store) {
  EXPECT_THAT(store.ColumnSizes(), Each(store.Size()));
}

// Ten lines: line i comes from segment 100 + i, edgels [2i, 2i + 1 + i], geometry (i, 0)-(i, i+1).
LineStore TenLines() {
  LineStore store;
  for (uint32_t i = 0; i < 10; ++i) {
    const LineId id = store.Append(SegmentId(100 + i), 2 * i, 3 * i + 1);
    const auto f = static_cast<float>(i);
    store.SetGeometry(id, f, 0.0f, f, f + 1.0f);
    store.set_significance(id, 10.0f * f);
  }
  return store;
}

TEST(LineStore, AppendKeepsColumnsInSync) {
  LineStore store;
  ExpectColumnsInSync(store);
  for (uint32_t i = 0; i < 5; ++i) {
    store.Append(SegmentId(i), i, i + 2);
    EXPECT_EQ(store.Size(), i + 1);
    ExpectColumnsInSync(store);
  }
}

TEST(LineStore, AppendReturnsDenseIds) {
  LineStore store;
  store.Reserve(4);
  EXPECT_EQ(store.Append(SegmentId(7), 0, 3), LineId(0));
  EXPECT_EQ(store.Append(SegmentId(7), 3, 9), LineId(1));
  EXPECT_EQ(store.segment(LineId(1)), SegmentId(7));
  EXPECT_EQ(store.first_edgel(LineId(1)), 3u);
  EXPECT_EQ(store.last_edgel(LineId(1)), 9u);
  EXPECT_EQ(store.edgel_count(LineId(1)), 7u);
  EXPECT_EQ(store.edgel_count(LineId(0)), 4u);
}

TEST(LineStore, SetGeometryDerivesLength) {
  LineStore store;
  const LineId id = store.Append(SegmentId(0), 0, 5);
  store.SetGeometry(id, 1.0f, 2.0f, 4.0f, 6.0f);
  EXPECT_EQ(store.x1(id), 1.0f);
  EXPECT_EQ(store.y1(id), 2.0f);
  EXPECT_EQ(store.x2(id), 4.0f);
  EXPECT_EQ(store.y2(id), 6.0f);
  EXPECT_FLOAT_EQ(store.length(id), 5.0f);
}

TEST(LineStore, CompactKeepsColumnsInSync) {
  LineStore store = TenLines();
  std::vector<uint8_t> keep(10, 0);
  for (std::size_t i = 1; i < 10; i += 2) keep[i] = 1;
  store.Compact(keep);
  ASSERT_EQ(store.Size(), 5u);
  ExpectColumnsInSync(store);
}

TEST(LineStore, CompactKeepsOrderAndReassignsIds) {
  LineStore store = TenLines();
  std::vector<uint8_t> keep(10, 0);
  for (std::size_t i = 1; i < 10; i += 2) keep[i] = 1;
  store.Compact(keep);
  ASSERT_EQ(store.Size(), 5u);
  for (uint32_t k = 0; k < 5; ++k) {
    const LineId id(k);
    const uint32_t old = 2 * k + 1;  // the k-th kept line
    const auto f = static_cast<float>(old);
    EXPECT_EQ(store.segment(id), SegmentId(100 + old));
    EXPECT_EQ(store.first_edgel(id), 2 * old);
    EXPECT_EQ(store.last_edgel(id), 3 * old + 1);
    EXPECT_EQ(store.x1(id), f);
    EXPECT_EQ(store.y2(id), f + 1.0f);
    EXPECT_FLOAT_EQ(store.length(id), f + 1.0f);
    EXPECT_EQ(store.significance(id), 10.0f * f);
  }
}

TEST(LineStore, CompactWithNothingKeptEmptiesTheStore) {
  LineStore store = TenLines();
  store.Compact(std::vector<uint8_t>(10, 0));
  EXPECT_EQ(store.Size(), 0u);
  ExpectColumnsInSync(store);
  // The store is usable again afterwards.
  EXPECT_EQ(store.Append(SegmentId(1), 0, 2), LineId(0));
  ExpectColumnsInSync(store);
}

TEST(LineStore, CompactAcceptsALongerMask) {
  LineStore store = TenLines();
  std::vector<uint8_t> keep(32, 1);
  keep[0] = 0;
  store.Compact(keep);
  EXPECT_EQ(store.Size(), 9u);
  ExpectColumnsInSync(store);
  EXPECT_EQ(store.segment(LineId(0)), SegmentId(101));
}

TEST(LineStore, ClearEmptiesEveryColumn) {
  LineStore store = TenLines();
  store.Clear();
  EXPECT_EQ(store.Size(), 0u);
  ExpectColumnsInSync(store);
}

}  // namespace
}  // namespace gestalt
