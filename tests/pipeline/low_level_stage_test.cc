// The low-level stage run with an Executor (pipeline/low_level_stage.h) gives bit-identical
// output at every thread count: the serial reference (Executor(1), which is RunLowLevelSerial)
// against 2, 3 and 4 threads, frame by frame.
#include "pipeline/low_level_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <vector>

#include "tests/support/line_records.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::LineRecord;
using testing::RecordsOf;
using testing::ViewOfMat;

constexpr std::size_t kLargeImage = 2;

// Test images: textured scenes (many chains and lines, so several chunks of each), one with
// noise, and a size that is not a multiple of the band height.
std::vector<cv::Mat> Images() {
  std::vector<cv::Mat> images;
  images.push_back(testing::RandomPolygonScene({640, 480}, 80, /*seed=*/1, 0));
  cv::Mat noisy = testing::RandomPolygonScene({640, 480}, 40, /*seed=*/2, 0);
  testing::AddGaussianNoise(noisy, 5.0, /*seed=*/3);
  images.push_back(noisy);
  images.push_back(testing::RandomPolygonScene({1000, 707}, 250, /*seed=*/4, 0));  // kLargeImage
  images.push_back(testing::FlatImage({64, 64}, 10));
  return images;
}

void ExpectSameSummary(const LowLevelSummary& a, const LowLevelSummary& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.thresholds.high, b.thresholds.high);
  EXPECT_EQ(a.thresholds.low, b.thresholds.low);
  EXPECT_EQ(a.maxima, b.maxima);
  EXPECT_EQ(a.edgels, b.edgels);
  EXPECT_EQ(a.segments, b.segments);
  EXPECT_EQ(a.lines, b.lines);
  EXPECT_EQ(a.p_e, b.p_e);
  EXPECT_EQ(a.p_ee, b.p_ee);
}

class RunLowLevelThreads : public ::testing::TestWithParam<int> {};

TEST_P(RunLowLevelThreads, OutputEqualsTheSerialReference) {
  const Executor serial(1);
  const Executor parallel(GetParam());
  ASSERT_EQ(parallel.threads(), GetParam());
  const LowLevelOptions options;
  LowLevelFrame reference, frame;  // `frame` is reused across images, as in a stream
  std::size_t image_index = 0;
  for (const cv::Mat& image : Images()) {
    SCOPED_TRACE("image " + std::to_string(image_index++));
    serial.Run([&] { RunLowLevel(ViewOfMat(image), options, serial, reference); });
    parallel.Run([&] { RunLowLevel(ViewOfMat(image), options, parallel, frame); });
    ExpectSameSummary(frame.summary(), reference.summary());
    const std::vector<LineRecord> want = RecordsOf(reference.lines());
    const std::vector<LineRecord> got = RecordsOf(frame.lines());
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << "line " << i;
    // The edgels too, bit for bit.
    ASSERT_EQ(frame.segments().EdgelCount(), reference.segments().EdgelCount());
    EXPECT_TRUE(std::equal(frame.segments().x().begin(), frame.segments().x().end(),
                           reference.segments().x().begin()));
    EXPECT_TRUE(std::equal(frame.segments().y().begin(), frame.segments().y().end(),
                           reference.segments().y().begin()));
  }
}

TEST_P(RunLowLevelThreads, TexturedImageSpansSeveralChunks) {
  // Guards the test above: the parallel phases must really have several pieces of work.
  const cv::Mat image = Images()[kLargeImage];
  const Executor parallel(GetParam());
  LowLevelFrame frame;
  parallel.Run([&] { RunLowLevel(ViewOfMat(image), {}, parallel, frame); });
  EXPECT_GT(frame.BandCount(), 1);
  EXPECT_GT(frame.ChainChunkCount(), 1);
  EXPECT_GT(frame.summary().lines, static_cast<uint32_t>(kLinesPerChunk));
}

INSTANTIATE_TEST_SUITE_P(RunLowLevel, RunLowLevelThreads, ::testing::Values(2, 3, 4),
                         ::testing::PrintToStringParamName());

TEST(Executor, ThreadCount) {
  EXPECT_EQ(Executor(1).threads(), 1);
  EXPECT_EQ(Executor(2).threads(), 2);
  EXPECT_GE(Executor(0).threads(), 1);   // all hardware threads
  EXPECT_GE(Executor(-3).threads(), 1);  // likewise
}

TEST(Executor, ForVisitsEveryIndexOnce) {
  for (const int threads : {1, 2, 4}) {
    const Executor executor(threads);
    constexpr int kCount = 1000;
    std::vector<std::atomic<int>> visits(kCount);
    executor.Run([&] { executor.For(kCount, [&](int i) { visits[i].fetch_add(1); }); });
    for (int i = 0; i < kCount; ++i) ASSERT_EQ(visits[i].load(), 1) << "index " << i;
    int calls = 0;
    executor.Run([&] { executor.For(0, [&](int) { ++calls; }); });
    EXPECT_EQ(calls, 0);
  }
}

}  // namespace
}  // namespace gestalt
