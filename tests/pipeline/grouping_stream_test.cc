// Tests of the grouping stage inside StreamProcessor (pipeline/stream.h): with a budget in
// cycles the grouper's output -- its lines after splits and every column of the three junction
// stores -- is the same at 1 and 2 threads, frame by frame, and the same as a grouper run by
// hand on the frame's low-level output.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/line_grouping.h"
#include "engine/low_level.h"
#include "pipeline/stream.h"
#include "tests/support/junction_records.h"
#include "tests/support/line_records.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::JunctionRecords;
using testing::JunctionRecordsOf;
using testing::LineRecord;
using testing::RecordsOf;

constexpr std::size_t kFrames = 8;
constexpr int64_t kCycles = 3000;

// Frame i: a seeded textured scene, every third one noisy, in two sizes.
Status MakeFrame(std::size_t index, cv::Mat& image) {
  const cv::Size size = index % 2 == 0 ? cv::Size(640, 480) : cv::Size(400, 300);
  image = testing::RandomPolygonScene(size, 25, /*seed=*/500 + index, 0);
  if (index % 3 == 0) testing::AddGaussianNoise(image, 4.0, /*seed=*/index);
  return Status::Ok();
}

struct Grouped {
  std::size_t index = 0;
  bool ok = false;
  std::vector<LineRecord> lines;
  JunctionRecords junctions;
  LineGroupingSummary summary;
};

std::vector<Grouped> RunStream(int threads, int frames_in_flight) {
  StreamOptions options;
  options.threads = threads;
  options.frames_in_flight = frames_in_flight;
  options.budget = Budget::Cycles(kCycles);
  StreamProcessor processor(options);
  std::vector<Grouped> out;
  processor.Run(kFrames, MakeFrame, [&](const Frame& f) {
    out.push_back({f.index, f.status.ok(), RecordsOf(f.gestalts.grouper().lines()),
                   JunctionRecordsOf(f.gestalts.grouper()), f.gestalts.grouper().summary()});
  });
  return out;
}

class GroupingStreamThreads : public ::testing::TestWithParam<int> {};

TEST_P(GroupingStreamThreads, GrouperOutputEqualsTheSerialRun) {
  const std::vector<Grouped> serial = RunStream(1, 0);
  const std::vector<Grouped> parallel = RunStream(2, GetParam());
  ASSERT_EQ(serial.size(), kFrames);
  ASSERT_EQ(parallel.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    ASSERT_TRUE(serial[i].ok);
    ASSERT_TRUE(parallel[i].ok);
    EXPECT_EQ(parallel[i].index, i);
    const LineGroupingSummary& s = serial[i].summary;
    EXPECT_EQ(s.stop, StopReason::kCycles);
    EXPECT_EQ(s.cycles, kCycles);
    EXPECT_GT(s.l_junctions, 0u);
    EXPECT_EQ(parallel[i].summary.cycles, s.cycles);
    EXPECT_EQ(parallel[i].summary.steps, s.steps);
    EXPECT_EQ(parallel[i].summary.splits, s.splits);
    EXPECT_EQ(parallel[i].lines, serial[i].lines);
    EXPECT_EQ(parallel[i].junctions.collinearities, serial[i].junctions.collinearities);
    EXPECT_EQ(parallel[i].junctions.l_junctions, serial[i].junctions.l_junctions);
    EXPECT_EQ(parallel[i].junctions.t_junctions, serial[i].junctions.t_junctions);
  }
}

INSTANTIATE_TEST_SUITE_P(StreamProcessor, GroupingStreamThreads, ::testing::Values(2, 3),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return "InFlight" + std::to_string(p.param);
                         });

TEST(StreamProcessor, GroupingEqualsAGrouperRunByHand) {
  // The stage is a thin adapter: Prepare with the stream's options, Run with its cycles.
  const std::vector<Grouped> streamed = RunStream(2, 2);
  ASSERT_EQ(streamed.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    cv::Mat image;
    ASSERT_TRUE(MakeFrame(i, image).ok());
    LowLevelFrame frame;
    RunLowLevelSerial(testing::ViewOfMat(image), LowLevelOptions{}, frame);
    LineGrouper grouper;
    const EdgeMapView grey = frame.edge_map();  // as the Gestalt tree prepares its grouper
    grouper.Prepare(frame.lines(), frame.segments(), frame.summary(), LineGroupingOptions{},
                    nullptr, &grey);
    grouper.Run(Budget::Cycles(kCycles));
    EXPECT_EQ(streamed[i].lines, RecordsOf(grouper.lines()));
    EXPECT_EQ(streamed[i].junctions, JunctionRecordsOf(grouper));
  }
}

}  // namespace
}  // namespace gestalt
