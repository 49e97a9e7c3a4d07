// Tests of the library API (pipeline/detector.h and the sequential FrameSource of
// pipeline/stream.h): one call detects the drawn cube; repeated calls are reproducible; the
// observer sees every hypothesis of every type exactly once, as it appears; a sequential
// source of frames that change size gives, at any thread count and frames in flight, what the
// serial run gives, and ends where the source ends.
#include "pipeline/detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tests/support/junction_records.h"
#include "tests/support/line_records.h"
#include "tests/support/synthetic_images.h"

namespace gestalt {
namespace {

using testing::JunctionRecords;
using testing::JunctionRecordsOf;
using testing::LineRecord;
using testing::RecordsOf;

constexpr int64_t kCycles = 20000;

// Three flat-shaded faces meeting at c (as in the CLI's evaluator test), shifted by k pixels.
cv::Mat CubeImage(int k = 0, cv::Size size = {640, 480}) {
  const cv::Point2d c(330 + k, 250 + k);
  const cv::Point2d e[3] = {{2, 92}, {-104, -28}, {96, -36}};
  cv::Mat image = testing::FlatImage(size, 40);
  const uint8_t greys[3] = {140, 210, 90};
  for (int f = 0; f < 3; ++f) {
    const cv::Point2d a = e[f], b = e[(f + 1) % 3];
    testing::FillPolygon(image, {c, c + a, c + a + b, c + b}, greys[f]);
  }
  return image;
}

StreamOptions CycleOptions(int threads) {
  StreamOptions o;
  o.threads = threads;
  o.budget = Budget::Cycles(kCycles);
  return o;
}

TEST(Detector, OneCallFindsTheDrawnCube) {
  Detector detector(CycleOptions(1));
  const Frame& f = detector.Detect(CubeImage());
  ASSERT_TRUE(f.status.ok()) << f.status.message();
  const std::vector<CubeId> cubes = DetectedCubes(f.gestalts.cubes());
  ASSERT_FALSE(cubes.empty());
  // Strongest first.
  for (std::size_t i = 1; i < cubes.size(); ++i) {
    EXPECT_GE(f.gestalts.cubes().sig(cubes[i - 1]), f.gestalts.cubes().sig(cubes[i]));
  }
  EXPECT_GT(f.total_ms, 0.0);
}

// StreamOptions::max_size: a large image is detected on a copy scaled to it, and the frame
// says by how much; by default (0) the library works at the image's own size.
TEST(Detector, MaxSizeDetectsLargeImagesOnAScaledCopy) {
  const cv::Mat big = CubeImage(0, {1280, 960});
  StreamOptions o = CycleOptions(1);
  Detector plain(o);
  const Frame& full = plain.Detect(big);
  ASSERT_TRUE(full.status.ok()) << full.status.message();
  EXPECT_EQ(full.gray.size(), big.size());
  EXPECT_EQ(full.scale_x, 1.0);
  o.max_size = 640;
  Detector scaled(o);
  const Frame& f = scaled.Detect(big);
  ASSERT_TRUE(f.status.ok()) << f.status.message();
  EXPECT_EQ(f.gray.size(), cv::Size(640, 480));
  EXPECT_EQ(f.scale_x, 0.5);
  EXPECT_EQ(f.scale_y, 0.5);
  EXPECT_EQ(f.low_level.summary().width, 640);
  // The drawn cube (its common vertex at 330, 250 of the big image) is found at half the
  // place: (330 + 0.5) * 0.5 - 0.5 = 164.75.
  const std::vector<CubeId> cubes = DetectedCubes(f.gestalts.cubes());
  ASSERT_FALSE(cubes.empty());
  bool near = false;
  for (const CubeId c : cubes) {
    const Vec2 v = f.gestalts.cubes().geometry(c).v[0];
    near = near || std::hypot(v.x - 164.75, v.y - 124.75) < 2.0;
  }
  EXPECT_TRUE(near);
  // A bad bound is refused by the options' check.
  o.max_size = 10;
  EXPECT_FALSE(o.Validate().ok());
}

// A green square on red of the same grey level (BGR2GRAY: 0.587 x 100 and 0.299 x 196), large
// enough to be scaled down: only colour edges see it, on chroma planes scaled with the grey.
TEST(Detector, ColourEdgesOnAScaledFrame) {
  cv::Mat image(960, 1280, CV_8UC3, cv::Scalar(0, 0, 196));
  image(cv::Rect(400, 300, 400, 300)).setTo(cv::Scalar(0, 100, 0));
  StreamOptions o = CycleOptions(1);
  o.max_size = 640;
  Detector grey(o);
  const Frame& g = grey.Detect(image);
  ASSERT_TRUE(g.status.ok()) << g.status.message();
  EXPECT_FALSE(g.has_colour);
  EXPECT_EQ(g.low_level.lines().Size(), 0u);
  o.low_level.edges.colour = true;
  Detector colour(o);
  const Frame& c = colour.Detect(image);
  ASSERT_TRUE(c.status.ok()) << c.status.message();
  EXPECT_TRUE(c.has_colour);
  EXPECT_EQ(c.chroma[0].size(), cv::Size(640, 480));
  EXPECT_EQ(c.chroma[1].size(), cv::Size(640, 480));
  EXPECT_GE(c.low_level.lines().Size(), 4u);  // the square's sides, at half the size
}

TEST(Detector, OneCallFindsTheDrawnEllipse) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::ellipse(image, cv::Point(300, 250), cv::Size(120, 60), 30, 0, 360, cv::Scalar(60, 60, 60),
              cv::FILLED, cv::LINE_AA);
  Detector detector(CycleOptions(1));
  const Frame& f = detector.Detect(image);
  ASSERT_TRUE(f.status.ok()) << f.status.message();
  const EllipseStore& store = f.low_level.ellipses();
  const std::vector<EllipseId> found = DetectedEllipses(store);
  ASSERT_EQ(found.size(), 1u);
  const Ellipse& e = store.ellipse(found[0]);
  // cv::ellipse draws the antialiased boundary about 0.6 px outside the nominal axes
  // (tests/engine/ellipses_test.cc measures it); 1.5 px covers it.
  EXPECT_NEAR(e.cx, 300, 1.0);
  EXPECT_NEAR(e.cy, 250, 1.0);
  EXPECT_NEAR(e.a, 120, 1.5);
  EXPECT_NEAR(e.b, 60, 1.5);
  EXPECT_NEAR(e.angle * 180 / 3.14159265358979, 30, 1.0);
  EXPECT_FALSE(store.masked_by(found[0]).valid());
  // No cylinder or ball here: the frame reports what the stage found.
  EXPECT_EQ(DetectedEllipses(f), found);
  // A failed frame in the same slot reports none (its status, not the last frame's verdicts).
  const Frame& bad = detector.Detect(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.5)));
  EXPECT_FALSE(bad.status.ok());
  EXPECT_TRUE(DetectedEllipses(bad).empty());
}

// A Lambert-lit ball's outline is an ellipse the stage reports, but no flat circle: the
// frame's verdicts leave it out (engine/ellipse_verdicts.h, the shading test).
TEST(Detector, ShadedBallIsNoReportedEllipse) {
  cv::Mat image(480, 640, CV_8U, cv::Scalar(120));
  const double cx = 320, cy = 240, a = 80, b = 72, lx = -0.5, ly = -0.3;
  const double lz = std::sqrt(1 - lx * lx - ly * ly);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const double nx = (x - cx) / a, ny = (y - cy) / b, r2 = nx * nx + ny * ny;
      if (r2 > 1) continue;
      const double lambert = std::max(0.0, nx * lx + ny * ly + std::sqrt(1 - r2) * lz);
      image.at<uint8_t>(y, x) = static_cast<uint8_t>(30 + 170 * lambert);
    }
  }
  Detector detector(CycleOptions(1));
  const Frame& f = detector.Detect(image);
  ASSERT_TRUE(f.status.ok()) << f.status.message();
  EXPECT_FALSE(DetectedEllipses(f.low_level.ellipses()).empty());
  EXPECT_TRUE(DetectedEllipses(f).empty());
}

TEST(Detector, RepeatedCallsAreReproducibleAndABadImageIsAStatus) {
  Detector detector(CycleOptions(2));
  const JunctionRecords first = JunctionRecordsOf(detector.Detect(CubeImage()).gestalts.grouper());
  (void)detector.Detect(testing::RandomPolygonScene({320, 240}, 20, /*seed=*/3, 0));
  const Frame& again = detector.Detect(CubeImage());
  EXPECT_EQ(JunctionRecordsOf(again.gestalts.grouper()), first);
  const Frame& bad = detector.Detect(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.5)));
  EXPECT_FALSE(bad.status.ok());
  EXPECT_TRUE(detector.Detect(CubeImage(), Budget::Cycles(10)).status.ok());
}

TEST(Detector, ObserverSeesEveryHypothesisOnceInCreationOrder) {
  StreamOptions options = CycleOptions(1);
  std::map<GestaltType, std::vector<uint32_t>> seen;
  options.observer = [&](const Frame&, const GestaltEvent& e) { seen[e.type].push_back(e.id); };
  Detector detector(options);
  seen.clear();  // the warm-up frame is observed too
  const Frame& f = detector.Detect(CubeImage());
  const GestaltTree& t = f.gestalts;
  const std::map<GestaltType, uint32_t> sizes = {
      {GestaltType::kCollinearity, t.grouper().collinearities().Size()},
      {GestaltType::kLJunction, t.grouper().l_junctions().Size()},
      {GestaltType::kClosure, t.closures().Size()},
      {GestaltType::kRectangle, t.rectangles().Size()},
      {GestaltType::kFlap, t.flaps().Size()},
      {GestaltType::kCube, t.cubes().Size()}};
  for (const auto& [type, size] : sizes) {
    SCOPED_TRACE(GestaltTypeName(type));
    ASSERT_GT(size, 0u);
    const std::vector<uint32_t>& ids = seen[type];
    // Collinearities and Ls that join split pieces are made "without informing anyone"
    // (reference 4.1), so junctions may be fewer; every other type is reported in full.
    if (type == GestaltType::kCollinearity || type == GestaltType::kLJunction) {
      EXPECT_LE(ids.size(), size);
    } else {
      ASSERT_EQ(ids.size(), size);
    }
    for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_LT(ids[i - 1], ids[i]);
  }
}

// A camera-like source: frames in order, changing size, ending after kFrames.
class SequentialFrames final : public FrameSource {
 public:
  static constexpr std::size_t kFrames = 7;
  bool sequential() const override { return true; }
  Status Read(std::size_t index, cv::Mat& image, double& timestamp_ms, bool& end) override {
    EXPECT_EQ(index, next_) << "read out of order";
    next_ = index + 1;
    end = index >= kFrames;
    if (end) return Status::Ok();
    if (index == 3) return DataLoss("frame 3 is lost");
    image = CubeImage(static_cast<int>(index) * 3,
                      index % 2 == 0 ? cv::Size(640, 480) : cv::Size(500, 400));
    timestamp_ms = 40.0 * static_cast<double>(index);
    return Status::Ok();
  }

 private:
  std::size_t next_ = 0;
};

struct Seen {
  std::size_t index;
  bool ok;
  double timestamp_ms;
  std::vector<LineRecord> lines;
  JunctionRecords junctions;
  uint32_t cubes;
};

std::vector<Seen> RunSequential(int threads, int frames_in_flight) {
  StreamOptions options = CycleOptions(threads);
  options.frames_in_flight = frames_in_flight;
  StreamProcessor processor(options);
  SequentialFrames source;
  std::vector<Seen> out;
  const std::size_t delivered = processor.Run(source, [&](const Frame& f) {
    out.push_back({f.index, f.status.ok(), f.timestamp_ms, RecordsOf(f.gestalts.grouper().lines()),
                   JunctionRecordsOf(f.gestalts.grouper()), f.gestalts.cubes().Size()});
  });
  EXPECT_EQ(delivered, out.size());
  return out;
}

TEST(StreamProcessor, SequentialSourceEqualsTheSerialRunAtAnyThreadsAndFramesInFlight) {
  const std::vector<Seen> serial = RunSequential(1, 1);
  ASSERT_EQ(serial.size(), SequentialFrames::kFrames);
  EXPECT_FALSE(serial[3].ok);
  for (const auto& [threads, in_flight] :
       std::vector<std::pair<int, int>>{{2, 1}, {2, 2}, {2, 4}, {1, 4}}) {
    SCOPED_TRACE(::testing::Message() << threads << " threads, " << in_flight << " in flight");
    const std::vector<Seen> run = RunSequential(threads, in_flight);
    ASSERT_EQ(run.size(), serial.size());
    for (std::size_t i = 0; i < run.size(); ++i) {
      EXPECT_EQ(run[i].index, i);
      EXPECT_EQ(run[i].ok, serial[i].ok);
      if (!serial[i].ok) continue;  // a failed frame's stores are not its own
      EXPECT_EQ(run[i].timestamp_ms, serial[i].timestamp_ms);
      EXPECT_EQ(run[i].lines, serial[i].lines);
      EXPECT_EQ(run[i].junctions, serial[i].junctions);
      EXPECT_EQ(run[i].cubes, serial[i].cubes);
    }
  }
}

}  // namespace
}  // namespace gestalt
