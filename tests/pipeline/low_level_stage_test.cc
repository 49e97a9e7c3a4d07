// The low-level stage run with an Executor (pipeline/low_level_stage.h) gives bit-identical
// output at every thread count: the serial reference (Executor(1), which is RunLowLevelSerial)
// against 2, 3 and 4 threads, frame by frame -- lines, and the curve branch's arcs and
// ellipses.
#include "pipeline/low_level_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "pipeline/image_io.h"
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
  EXPECT_EQ(a.edgel_noise_px, b.edgel_noise_px);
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

// --- The curve branch: arcs and ellipses ---

bool Same(float a, float b) { return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b); }
bool Same(double a, double b) { return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b); }

// Every column of both stores, bit for bit (so -0 != +0 and NaN == NaN).
void ExpectSameCurves(const LowLevelFrame& got, const LowLevelFrame& want) {
  const ArcStore& ga = got.arcs();
  const ArcStore& wa = want.arcs();
  ASSERT_EQ(ga.Size(), wa.Size());
  for (uint32_t i = 0; i < wa.Size(); ++i) {
    const ArcId id(i);
    ASSERT_EQ(ga.segment(id).value, wa.segment(id).value) << "arc " << i;
    ASSERT_EQ(ga.first_edgel(id), wa.first_edgel(id)) << "arc " << i;
    ASSERT_EQ(ga.last_edgel(id), wa.last_edgel(id)) << "arc " << i;
    ASSERT_TRUE(Same(ga.significance(id), wa.significance(id))) << "arc " << i;
    const ArcGeometry& g = ga.geometry(id);
    const ArcGeometry& w = wa.geometry(id);
    ASSERT_EQ(g.reversed, w.reversed) << "arc " << i;
    const float gv[] = {g.cx, g.cy, g.r,   g.start_angle, g.span, g.sx, g.sy,
                        g.ex, g.ey, g.stx, g.sty,         g.etx,  g.ety};
    const float wv[] = {w.cx, w.cy, w.r,   w.start_angle, w.span, w.sx, w.sy,
                        w.ex, w.ey, w.stx, w.sty,         w.etx,  w.ety};
    for (std::size_t k = 0; k < std::size(gv); ++k) {
      ASSERT_TRUE(Same(gv[k], wv[k])) << "arc " << i << " geometry field " << k;
    }
    for (std::size_t k = 0; k < wa.moments(id).m.size(); ++k) {
      ASSERT_TRUE(Same(ga.moments(id).m[k], wa.moments(id).m[k])) << "arc " << i << " m" << k;
    }
  }
  const EllipseStore& ge = got.ellipses();
  const EllipseStore& we = want.ellipses();
  ASSERT_EQ(ge.Size(), we.Size());
  for (uint32_t i = 0; i < we.Size(); ++i) {
    const EllipseId id(i);
    const Ellipse& g = ge.ellipse(id);
    const Ellipse& w = we.ellipse(id);
    ASSERT_TRUE(Same(g.cx, w.cx) && Same(g.cy, w.cy) && Same(g.a, w.a) && Same(g.b, w.b) &&
                Same(g.angle, w.angle))
        << "ellipse " << i;
    ASSERT_TRUE(Same(ge.support(id), we.support(id))) << "ellipse " << i;
    ASSERT_TRUE(Same(ge.coverage(id), we.coverage(id))) << "ellipse " << i;
    ASSERT_TRUE(Same(ge.score(id), we.score(id))) << "ellipse " << i;
    ASSERT_TRUE(Same(ge.rms(id), we.rms(id))) << "ellipse " << i;
    ASSERT_EQ(ge.masked_by(id).value, we.masked_by(id).value) << "ellipse " << i;
    const auto garcs = ge.arcs(id);
    const auto warcs = we.arcs(id);
    ASSERT_EQ(garcs.size(), warcs.size()) << "ellipse " << i;
    for (std::size_t k = 0; k < warcs.size(); ++k) {
      ASSERT_EQ(garcs[k].value, warcs[k].value) << "ellipse " << i << " arc " << k;
    }
  }
  const LowLevelSummary& gs = got.summary();
  const LowLevelSummary& ws = want.summary();
  EXPECT_EQ(gs.arcs, ws.arcs);
  EXPECT_EQ(gs.ellipses.arc_junctions, ws.ellipses.arc_junctions);
  EXPECT_EQ(gs.ellipses.groups, ws.ellipses.groups);
  EXPECT_EQ(gs.ellipses.candidates, ws.ellipses.candidates);
  EXPECT_EQ(gs.ellipses.ellipses, ws.ellipses.ellipses);
}

// Scenes for the curve branch: filled ellipses (with a ring and overlaps) over polygons, and
// block noise (over a thousand arcs: several fit chunks of kArcsPerChunk).
std::vector<cv::Mat> CurveImages() {
  std::vector<cv::Mat> images;
  cv::Mat scene = testing::RandomPolygonScene({640, 480}, 20, /*seed=*/11, 0);
  cv::RNG rng(77);
  for (int k = 0; k < 12; ++k) {
    constexpr int kShift = 8;
    const double a = rng.uniform(15.0, 90.0), b = a * rng.uniform(0.2, 1.0);
    const cv::Point centre(static_cast<int>(rng.uniform(40.0, 600.0) * (1 << kShift)),
                           static_cast<int>(rng.uniform(40.0, 440.0) * (1 << kShift)));
    const cv::Size axes(static_cast<int>(a * (1 << kShift)), static_cast<int>(b * (1 << kShift)));
    const double angle = rng.uniform(0, 180);
    cv::ellipse(scene, centre, axes, angle, 0, 360, cv::Scalar(rng.uniform(0, 256)), cv::FILLED,
                cv::LINE_AA, kShift);
    if (k % 3 == 0) {  // a ring
      cv::ellipse(scene, centre, axes / 2, angle, 0, 360, cv::Scalar(rng.uniform(0, 256)),
                  cv::FILLED, cv::LINE_AA, kShift);
    }
  }
  cv::GaussianBlur(scene, scene, cv::Size(0, 0), 1.0);
  images.push_back(scene);
  cv::Mat blocks(60, 80, CV_8UC1), noise;
  cv::RNG(12345).fill(blocks, cv::RNG::UNIFORM, 0, 256);
  cv::resize(blocks, noise, {640, 480}, 0, 0, cv::INTER_NEAREST);
  images.push_back(noise);
  return images;
}

TEST_P(RunLowLevelThreads, ArcsAndEllipsesEqualTheSerialReference) {
  const Executor parallel(GetParam());
  const LowLevelOptions options;
  LowLevelFrame reference, frame;  // `frame` is reused across images, as in a stream
  std::vector<cv::Mat> images = CurveImages();
  for (const cv::Mat& image : Images()) images.push_back(image);
  bool any_ellipse = false, several_arc_chunks = false;
  for (std::size_t i = 0; i < images.size(); ++i) {
    SCOPED_TRACE("image " + std::to_string(i));
    RunLowLevelSerial(ViewOfMat(images[i]), options, reference);
    parallel.Run([&] { RunLowLevel(ViewOfMat(images[i]), options, parallel, frame); });
    ExpectSameSummary(frame.summary(), reference.summary());
    ExpectSameCurves(frame, reference);
    any_ellipse = any_ellipse || reference.summary().ellipses.ellipses > 0;
    several_arc_chunks = several_arc_chunks || reference.ArcChunkCount() > 1;
  }
  // Guards: the scenes exercise the whole branch.
  EXPECT_TRUE(any_ellipse);
  EXPECT_TRUE(several_arc_chunks);
}

INSTANTIATE_TEST_SUITE_P(RunLowLevel, RunLowLevelThreads, ::testing::Values(2, 3, 4),
                         ::testing::PrintToStringParamName());

// The parallel phases' chunks may run in any order: run every phase's chunks backwards, on a
// frame that held a smaller image before (as a stream reuses it), and the lines, the edgel
// noise, the arcs and the ellipses are those of the serial run. (FitLineChunk's chunk 0 once
// sized the noise column, zeroing what later chunks had written.)
TEST(LowLevelFrame, ChunksInAnyOrder) {
  const cv::Mat image = CurveImages()[1];  // block noise: several chunks of every kind
  const cv::Mat before = testing::RandomPolygonScene({640, 480}, 10, /*seed=*/5, 0);
  const LowLevelOptions options;
  LowLevelFrame reference, frame;
  RunLowLevelSerial(ViewOfMat(image), options, reference);
  RunLowLevelSerial(ViewOfMat(before), options, frame);
  ASSERT_LT(frame.lines().Size(), reference.lines().Size());
  const ImageView<const uint8_t> gray = ViewOfMat(image);
  frame.Prepare(gray.width, gray.height);
  for (int b = frame.BandCount() - 1; b >= 0; --b) frame.GradientBand(gray, options, b);
  for (int b = frame.BandCount() - 1; b >= 0; --b) frame.SuppressBand(options, b);
  frame.LinkEdges(options);
  for (int c = frame.ChainChunkCount() - 1; c >= 0; --c) {
    frame.CutArcChunk(options, c);
    frame.SplitChainChunk(options, c);
  }
  frame.CollectArcs(options);
  ASSERT_GT(frame.ArcChunkCount(), 1);
  for (int c = frame.ArcChunkCount() - 1; c >= 0; --c) frame.FitArcChunk(c);
  frame.CollectPieces(options);
  ASSERT_GT(frame.LineChunkCount(), 1);
  for (int c = frame.LineChunkCount() - 1; c >= 0; --c) frame.FitLineChunk(c);
  frame.FinishLines(options);
  frame.FindEllipses(options);
  ExpectSameSummary(frame.summary(), reference.summary());
  EXPECT_EQ(RecordsOf(frame.lines()), RecordsOf(reference.lines()));
  ExpectSameCurves(frame, reference);
}

// Green against red of the same grey level (BGR2GRAY weights: 0.587 x 100 = 58.7 and
// 0.299 x 196 = 58.6): the grey gradient sees nothing, the chroma planes a step of about 150.
TEST(ColourEdges, AnEdgeBetweenColoursOfEqualGreyNeedsTheChromaGradient) {
  cv::Mat bgr(240, 320, CV_8UC3, cv::Scalar(0, 100, 0));
  bgr.colRange(160, 320).setTo(cv::Scalar(0, 0, 196));
  cv::Mat gray;
  ASSERT_TRUE(ToGray8(bgr, gray).ok());
  double lo = 0, hi = 0;
  cv::minMaxLoc(gray, &lo, &hi);
  ASSERT_LE(hi - lo, 1.0);
  std::array<cv::Mat, 2> chroma;
  ASSERT_TRUE(ChromaPlanes(bgr, chroma));
  EXPECT_GE(std::abs(chroma[0].at<uint8_t>(0, 200) - chroma[0].at<uint8_t>(0, 100)), 120);

  LowLevelOptions options;
  const LowLevelInput colour(ViewOfMat(gray), {ViewOfMat(chroma[0]), ViewOfMat(chroma[1])});
  LowLevelFrame frame;
  RunLowLevelSerial(colour, options, frame);  // colour is off by default
  EXPECT_EQ(frame.lines().Size(), 0u);
  options.edges.colour = true;
  RunLowLevelSerial(ViewOfMat(gray), options, frame);  // no chroma given
  EXPECT_EQ(frame.lines().Size(), 0u);
  RunLowLevelSerial(colour, options, frame);
  ASSERT_EQ(frame.lines().Size(), 1u);
  const LineId line(0);
  // Pixel centres at integers: the step between columns 159 and 160 lies at x = 159.5.
  EXPECT_NEAR(frame.lines().x1(line), 159.5, 0.5);
  EXPECT_NEAR(frame.lines().x2(line), 159.5, 0.5);
  EXPECT_GT(std::abs(frame.lines().y2(line) - frame.lines().y1(line)), 200.0f);
  // What reads the gradient after the edges (shading, folds) sees the grey one: flat here.
  const EdgeMapView map = frame.edge_map();
  const std::size_t at = 120 * static_cast<std::size_t>(map.width) + 160;
  EXPECT_LE(std::abs(map.gx[at]) + std::abs(map.gy[at]), 2 * kGradientScale);
  EXPECT_GT(std::abs(map.edge_gx[at]), 50 * kGradientScale);
  options.edges.colour_weight = 0;
  RunLowLevelSerial(colour, options, frame);
  EXPECT_EQ(frame.lines().Size(), 0u);
  options.edges.colour_weight = 1.5f;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(ColourEdges, ChromaPlanesNeedEightBitColour) {
  std::array<cv::Mat, 2> chroma;
  EXPECT_FALSE(ChromaPlanes(cv::Mat(8, 8, CV_8UC1, cv::Scalar(9)), chroma));
  EXPECT_FALSE(ChromaPlanes(cv::Mat(8, 8, CV_16UC3, cv::Scalar(9, 9, 9)), chroma));
  EXPECT_TRUE(chroma[0].empty());
  // Grey pixels have no chroma: both planes at 128; BGRA's alpha is ignored.
  ASSERT_TRUE(ChromaPlanes(cv::Mat(8, 8, CV_8UC4, cv::Scalar(70, 70, 70, 3)), chroma));
  EXPECT_EQ(cv::countNonZero(chroma[0] != 128), 0);
  EXPECT_EQ(cv::countNonZero(chroma[1] != 128), 0);
}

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
