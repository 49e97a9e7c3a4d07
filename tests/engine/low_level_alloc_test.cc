// The steady state allocates nothing (STYLE.md, "Scratch is explicit and reused"): once a
// LowLevelFrame has been prepared for an image size, running the stage again on an image of
// that size performs no operator-new allocation. Uses the counting hook of
// tests/support/allocation_counter.cc, linked into this binary only.
#include <gtest/gtest.h>

#include "engine/line_grouping.h"
#include "engine/low_level.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::AllocationCount;
using testing::ViewOfMat;

const cv::Size kVga(640, 480);

TEST(AllocationCount, CountsOperatorNew) {
  AllocationCount count;
  std::vector<int> v;
  v.reserve(static_cast<std::size_t>(count.count()) + 100);  // size not known at compile time
  EXPECT_EQ(count.count(), 1);
  EXPECT_GE(v.capacity(), 100u);
}

TEST(RunLowLevelSerial, SecondFrameOfOneSizeAllocatesNothing) {
  const cv::Mat scene = testing::RandomPolygonScene(kVga, 60, /*seed=*/1, /*margin=*/0);
  cv::Mat noisy = testing::RandomPolygonScene(kVga, 20, /*seed=*/2, /*margin=*/0);
  testing::AddGaussianNoise(noisy, 5.0, /*seed=*/3);
  const LowLevelOptions options;
  LowLevelFrame frame;
  {
    AllocationCount first;
    RunLowLevelSerial(ViewOfMat(scene), options, frame);
    // The first frame sizes the buffers (shows that the counter sees the stage's allocations).
    EXPECT_GT(first.count(), 0);
  }
  ASSERT_GT(frame.summary().lines, 0u);
  {
    AllocationCount again;
    RunLowLevelSerial(ViewOfMat(scene), options, frame);
    EXPECT_EQ(again.count(), 0) << "same image";
  }
  {
    AllocationCount other;
    RunLowLevelSerial(ViewOfMat(noisy), options, frame);
    EXPECT_EQ(other.count(), 0) << "another image of the same size";
  }
  EXPECT_GT(frame.summary().edgels, 0u);
}

// Issue 3: no allocation per growth step in steady state. A grouper that has grown on a frame
// grows again on that frame (or one no bigger) without allocating: Prepare() reuses every
// store, and the cycles themselves allocate nothing.
TEST(LineGrouper, SecondRunOnAFrameAllocatesNothing) {
  const cv::Mat scene = testing::RandomPolygonScene(kVga, 40, /*seed=*/4, /*margin=*/0);
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(scene), LowLevelOptions{}, frame);
  ASSERT_GT(frame.summary().lines, 0u);
  LineGrouper grouper;
  constexpr int64_t kCycles = 20000;
  {
    AllocationCount first;
    grouper.Prepare(frame.lines(), frame.segments(), frame.summary(), LineGroupingOptions{});
    grouper.Run(Budget::Cycles(kCycles));
    EXPECT_GT(first.count(), 0);
  }
  ASSERT_GT(grouper.l_junctions().Size(), 0u);
  {
    AllocationCount again;
    grouper.Prepare(frame.lines(), frame.segments(), frame.summary(), LineGroupingOptions{});
    grouper.Run(Budget::Cycles(kCycles));
    EXPECT_EQ(again.count(), 0);
  }
}

}  // namespace
}  // namespace gestalt
