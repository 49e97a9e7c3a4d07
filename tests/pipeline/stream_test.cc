// Tests of StreamProcessor (pipeline/stream.h): with several frames in flight at 2 threads the
// sink sees every frame once, in index order, with lines bit-identical to the serial run;
// failing frames carry their status and do not stop the stream.
#include "pipeline/stream.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/line_records.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::LineRecord;
using testing::RecordsOf;

constexpr std::size_t kFrames = 12;

// Frame i: a seeded textured scene; every third one noisy, every fourth one colour, and two
// sizes, so a pool slot sees images of different sizes and formats.
Status MakeFrame(std::size_t index, cv::Mat& image) {
  const cv::Size size = index % 2 == 0 ? cv::Size(640, 480) : cv::Size(400, 300);
  cv::Mat gray = testing::RandomPolygonScene(size, 30, /*seed=*/100 + index, 0);
  if (index % 3 == 0) testing::AddGaussianNoise(gray, 5.0, /*seed=*/index);
  if (index % 4 == 0) {
    cv::Mat bgr;
    cv::merge(std::vector<cv::Mat>{gray, gray, gray}, bgr);
    image = bgr;
  } else {
    image = gray;
  }
  return Status::Ok();
}

// What the sink saw of one frame.
struct Delivered {
  std::size_t index = 0;
  bool ok = false;
  std::string message;
  std::vector<LineRecord> lines;
  uint32_t edgels = 0;
};

std::vector<Delivered> RunStream(const StreamOptions& options, std::size_t count,
                                 const LoadFn& load) {
  StreamProcessor processor(options);
  std::vector<Delivered> out;
  std::mutex mutex;  // the sink is serial by contract; the lock only makes a breach visible
  processor.Run(count, load, [&](const Frame& f) {
    std::unique_lock lock(mutex, std::try_to_lock);
    EXPECT_TRUE(lock.owns_lock()) << "sink entered concurrently";
    out.push_back({f.index, f.status.ok(), f.status.message(), RecordsOf(f.low_level.lines()),
                   f.low_level.summary().edgels});
  });
  return out;
}

StreamOptions Options(int threads, int frames_in_flight) {
  StreamOptions o;
  o.threads = threads;
  o.frames_in_flight = frames_in_flight;
  return o;
}

class StreamThreads : public ::testing::TestWithParam<int> {};

TEST_P(StreamThreads, FramesArriveInOrderAndEqualTheSerialRun) {
  const std::vector<Delivered> serial = RunStream(Options(1, 0), kFrames, MakeFrame);
  const std::vector<Delivered> parallel =
      RunStream(Options(2, /*frames_in_flight=*/GetParam()), kFrames, MakeFrame);
  ASSERT_EQ(serial.size(), kFrames);
  ASSERT_EQ(parallel.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(serial[i].index, i);
    EXPECT_EQ(parallel[i].index, i);
    ASSERT_TRUE(serial[i].ok) << serial[i].message;
    ASSERT_TRUE(parallel[i].ok) << parallel[i].message;
    EXPECT_GT(serial[i].lines.size(), 0u);
    EXPECT_EQ(parallel[i].edgels, serial[i].edgels);
    EXPECT_EQ(parallel[i].lines, serial[i].lines);
  }
}

INSTANTIATE_TEST_SUITE_P(StreamProcessor, StreamThreads, ::testing::Values(2, 3, 5),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return "InFlight" + std::to_string(p.param);
                         });

TEST(StreamProcessor, PoolSizeFollowsTheOptions) {
  EXPECT_EQ(StreamProcessor(Options(1, 0)).pool_size(), 1);
  EXPECT_EQ(StreamProcessor(Options(2, 0)).pool_size(), 2);  // one per thread
  EXPECT_EQ(StreamProcessor(Options(2, 4)).pool_size(), 4);
  EXPECT_EQ(StreamProcessor(Options(2, 4)).threads(), 2);
}

TEST(StreamProcessor, FailedLoadCarriesItsStatusToTheSink) {
  for (const int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const LoadFn load = [](std::size_t i, cv::Mat& image) -> Status {
      if (i == 3) return NotFound("frame three is missing");
      if (i == 5) throw std::runtime_error("decoder exploded");
      return MakeFrame(i, image);
    };
    const std::vector<Delivered> out = RunStream(Options(threads, 3), 8, load);
    ASSERT_EQ(out.size(), 8u);
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i].index, i);
      EXPECT_EQ(out[i].ok, i != 3 && i != 5) << "frame " << i;
    }
    EXPECT_EQ(out[3].message, "frame three is missing");
    EXPECT_NE(out[5].message.find("decoder exploded"), std::string::npos) << out[5].message;
  }
}

TEST(StreamProcessor, UnsupportedPixelFormatIsAFrameError) {
  const LoadFn load = [](std::size_t i, cv::Mat& image) -> Status {
    if (i == 1) {
      image = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.5));
      return Status::Ok();
    }
    return MakeFrame(i, image);
  };
  const std::vector<Delivered> out = RunStream(Options(2, 2), 3, load);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[0].ok);
  EXPECT_FALSE(out[1].ok);
  EXPECT_TRUE(out[2].ok);
}

TEST(StreamProcessor, ThrowingSinkDoesNotStopTheStream) {
  for (const int threads : {1, 2}) {
    StreamProcessor processor(Options(threads, 2));
    std::vector<std::size_t> seen;
    processor.Run(5, MakeFrame, [&](const Frame& f) {
      seen.push_back(f.index);
      if (f.index == 1) throw std::runtime_error("sink failed");
    });
    EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 3, 4})) << "threads " << threads;
  }
}

TEST(StreamProcessor, EmptyStreamCallsNoSink) {
  for (const int threads : {1, 2}) {
    StreamProcessor processor(Options(threads, 0));
    int calls = 0;
    processor.Run(0, MakeFrame, [&](const Frame&) { ++calls; });
    EXPECT_EQ(calls, 0);
  }
}

// A random-access source read concurrently whose frame 4 ends the stream only after frame 5
// was read (a stop request landing between two reads): the sink sees frames 0-3 and nothing
// after the gap.
class StopBetweenReads final : public FrameSource {
 public:
  bool sequential() const override { return false; }
  Status Read(std::size_t index, cv::Mat& image, double&, bool& end) override {
    if (index == 4) {
      // Wait (boundedly) for frame 5's read, so the end arrives after it.
      for (int i = 0; i < 200 && !read5_.load(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      end = true;
      return Status::Ok();
    }
    if (index > 5) {
      end = true;
      return Status::Ok();
    }
    if (index == 5) read5_.store(true);
    image = cv::Mat(120, 160, CV_8U, cv::Scalar(100 + 10 * static_cast<int>(index)));
    return Status::Ok();
  }

 private:
  std::atomic<bool> read5_{false};
};

TEST(StreamProcessor, NoFrameIsDeliveredPastAnEnd) {
  StreamProcessor processor(Options(2, /*frames_in_flight=*/4));
  StopBetweenReads source;
  std::vector<std::size_t> seen;
  const std::size_t delivered =
      processor.Run(source, [&](const Frame& f) { seen.push_back(f.index); });
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(delivered, 4u);
}

TEST(StreamOptions, ValidateRejectsNegativeCounts) {
  EXPECT_TRUE(StreamOptions{}.Validate().ok());
  EXPECT_EQ(Options(-1, 0).Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Options(1, -1).Validate().code(), StatusCode::kInvalidArgument);
  StreamOptions bad_low_level;
  bad_low_level.low_level.edges.low_ratio = 2.0f;
  EXPECT_FALSE(bad_low_level.Validate().ok());
}

}  // namespace
}  // namespace gestalt
