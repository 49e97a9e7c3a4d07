// The steady state allocates nothing (STYLE.md, "Scratch is explicit and reused"): once a
// LowLevelFrame has been prepared for an image size, running the stage again on an image of
// that size performs no operator-new allocation; nor does a LineGrouper or a whole GestaltTree
// run again on a frame it has run on, nor a tree that reserved room (GestaltCapacity) on a
// frame with more lines or hypotheses than any before it. Uses the counting hook of
// tests/support/allocation_counter.cc, linked into this binary only.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "engine/flat_hash.h"
#include "engine/gestalt_tree.h"
#include "engine/line_grouping.h"
#include "engine/low_level.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/shared_data.h"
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
  // Rows of thin bars: each bar's two long edges are a strip (a flat cap candidate), far more
  // strips than the scenes above gave; the strips' buffers are reserved too.
  cv::Mat bars = testing::FlatImage(kVga, 200);
  for (int y = 8; y + 6 < kVga.height; y += 16) {
    for (int x = 8; x + 24 < kVga.width; x += 32) {
      bars(cv::Rect(x, y, 24, 5)).setTo(cv::Scalar(60));
    }
  }
  {
    AllocationCount strips;
    RunLowLevelSerial(ViewOfMat(bars), options, frame);
    EXPECT_EQ(strips.count(), 0) << "a frame of many strips";
  }
  EXPECT_GT(frame.summary().lines, 1000u);
}

// Reserve() sizes a duplicate table up front: that many keys then go in without allocating,
// and it never shrinks.
TEST(FlatHashMap64, ReservedTableTakesThatManyKeysWithoutAllocating) {
  FlatHashMap64 map;
  map.Reserve(1000);
  EXPECT_GE(map.Capacity(), 1000u);
  {
    AllocationCount count;
    for (uint64_t i = 0; i < 1000; ++i) EXPECT_TRUE(map.Insert(i * 7919, static_cast<uint32_t>(i)));
    EXPECT_EQ(count.count(), 0);
  }
  const std::size_t capacity = map.Capacity();
  map.Reserve(10);
  EXPECT_EQ(map.Capacity(), capacity) << "never shrinks";
  map.Reserve(5000);  // a rehash keeps every key and value
  for (uint64_t i = 0; i < 1000; ++i) {
    const uint32_t* v = map.Find(i * 7919);
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(*v, i);
  }
  EXPECT_EQ(map.Size(), 1000u);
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

// The formers' duplicate tables: set and map semantics, and a cleared table takes as many keys
// again without allocating.
TEST(FlatHashMap64, ClearedTableTakesTheSameKeysWithoutAllocating) {
  FlatHashMap64 map;
  const auto key = [](uint64_t i) { return ((i % 37) << 32) | (i * 7); };  // packed id pairs
  for (int round = 0; round < 2; ++round) {
    AllocationCount count;
    for (uint64_t i = 0; i < 1000; ++i) EXPECT_TRUE(map.Insert(key(i), static_cast<uint32_t>(i)));
    for (uint64_t i = 0; i < 1000; ++i) EXPECT_FALSE(map.Insert(key(i), 5000));
    EXPECT_EQ(map.Size(), 1000u);
    if (round == 1) {
      EXPECT_EQ(count.count(), 0) << "a cleared table keeps its room";
    }
    for (uint64_t i = 0; i < 1000; ++i) {
      const uint32_t* v = map.Find(key(i));
      ASSERT_NE(v, nullptr);
      EXPECT_EQ(*v, i) << "the first value stays";
    }
    EXPECT_EQ(map.Find(key(1000)), nullptr);
    map.Clear();
    EXPECT_EQ(map.Find(key(0)), nullptr);
  }
}

// A cube drawn as three flat-shaded faces meeting at c, with edges c -> c + e[k] (the layout of
// tests/engine/gestalt_tree_test.cc's StandardCube, scaled).
void DrawCube(cv::Mat& img, cv::Point2d c, double scale, const std::array<uint8_t, 3>& greys) {
  const std::array<cv::Point2d, 3> e = {cv::Point2d(2, 92) * scale, cv::Point2d(-104, -28) * scale,
                                        cv::Point2d(96, -36) * scale};
  for (int k = 0; k < 3; ++k) {
    const cv::Point2d a = e[k], b = e[(k + 1) % 3];
    testing::FillPolygon(img, {c, c + a, c + a + b, c + b}, greys[k]);
  }
}

// Issue 7: the whole Gestalt tree allocates nothing in steady state. A tree that has run on a
// frame runs again on it, or on another frame of that size with fewer hypotheses, without
// allocating: every store and every former's scratch (search heaps, dedupe tables, corner
// lists) is cleared, never freed.
TEST(GestaltTree, SecondRunOnAFrameAllocatesNothing) {
  cv::Mat scene = testing::FlatImage(kVga, 50);
  DrawCube(scene, {140, 150}, 0.7, {150, 220, 100});
  DrawCube(scene, {470, 140}, 0.6, {130, 200, 80});
  DrawCube(scene, {300, 330}, 0.8, {160, 230, 110});
  testing::AddGaussianNoise(scene, 2.0, /*seed=*/3);
  cv::Mat fewer = testing::FlatImage(kVga, 50);  // one of the three cubes
  DrawCube(fewer, {300, 330}, 0.8, {160, 230, 110});
  testing::AddGaussianNoise(fewer, 2.0, /*seed=*/5);
  LowLevelFrame frame, other;
  RunLowLevelSerial(ViewOfMat(scene), LowLevelOptions{}, frame);
  RunLowLevelSerial(ViewOfMat(fewer), LowLevelOptions{}, other);
  const GestaltOptions options;
  constexpr int64_t kCycles = 40000;
  GestaltTree tree;
  const auto run = [&](const LowLevelFrame& f) {
    tree.Prepare(f, options);  // the whole frame: grey levels, ellipses, arcs
    tree.Run(Budget::Cycles(kCycles));
  };
  {
    AllocationCount first;
    run(frame);
    EXPECT_GT(first.count(), 0);
  }
  // Every former has had work (so every one's steady state is tested).
  const GestaltCounts n = tree.counts();
  ASSERT_GT(n.closures, 0u);
  ASSERT_GT(n.rectangles, 0u);
  ASSERT_GT(n.flaps, 0u);
  ASSERT_GT(n.cubes, 0u);
  {
    AllocationCount again;
    run(frame);
    EXPECT_EQ(again.count(), 0) << "same frame";
  }
  EXPECT_EQ(tree.counts().closures, n.closures);  // the same run again
  EXPECT_EQ(tree.counts().cubes, n.cubes);
  {
    AllocationCount smaller;
    run(other);
    EXPECT_EQ(smaller.count(), 0) << "a frame of the same size with fewer hypotheses";
  }
  EXPECT_GT(tree.counts().cubes, 0u);
  EXPECT_LT(tree.counts().closures, n.closures);
}

// The field-wise maximum of two capacities (what a set of frames needs at most).
GestaltCapacity Max(const GestaltCapacity& a, const GestaltCapacity& b) {
  GestaltCapacity m;
  auto& g = m.grouping;
  const auto& x = a.grouping;
  const auto& y = b.grouping;
  g.lines = std::max(x.lines, y.lines);
  g.line_pieces = std::max(x.line_pieces, y.line_pieces);
  g.collinearities = std::max(x.collinearities, y.collinearities);
  g.l_junctions = std::max(x.l_junctions, y.l_junctions);
  g.t_junctions = std::max(x.t_junctions, y.t_junctions);
  g.line_end_links = std::max(x.line_end_links, y.line_end_links);
  g.step_hits = std::max(x.step_hits, y.step_hits);
  g.overflow_words = std::max(x.overflow_words, y.overflow_words);
  m.closures = std::max(a.closures, b.closures);
  m.closure_steps = std::max(a.closure_steps, b.closure_steps);
  m.closure_lines = std::max(a.closure_lines, b.closure_lines);
  m.closure_heap = std::max(a.closure_heap, b.closure_heap);
  m.rectangles = std::max(a.rectangles, b.rectangles);
  m.rectangle_keys = std::max(a.rectangle_keys, b.rectangle_keys);
  m.flaps = std::max(a.flaps, b.flaps);
  m.cubes = std::max(a.cubes, b.cubes);
  m.cube_keys = std::max(a.cube_keys, b.cube_keys);
  m.cube_candidates = std::max(a.cube_candidates, b.cube_candidates);
  return m;
}

// Issue 7, growth: a tree that reserved room (GestaltTree::Reserve) runs frame after frame,
// each with more lines, junctions and hypotheses than any before it, without allocating --
// after the first frame, whose Prepare() sizes the per-pixel buffers of the image size. Without
// the reservation the same sequence grows the stores (so the test sees a missing one).
TEST(GestaltTree, ReservedRoomCoversFramesWithMoreThanAnyBefore) {
  cv::Mat a = testing::FlatImage(kVga, 50);  // one cube
  DrawCube(a, {300, 330}, 0.8, {160, 230, 110});
  testing::AddGaussianNoise(a, 2.0, /*seed=*/5);
  cv::Mat b = testing::FlatImage(kVga, 50);  // three cubes
  DrawCube(b, {140, 150}, 0.7, {150, 220, 100});
  DrawCube(b, {470, 140}, 0.6, {130, 200, 80});
  DrawCube(b, {300, 330}, 0.8, {160, 230, 110});
  testing::AddGaussianNoise(b, 2.0, /*seed=*/3);
  cv::Mat c = testing::RandomPolygonScene(kVga, 40, /*seed=*/7, /*margin=*/0);  // and clutter
  DrawCube(c, {140, 150}, 0.7, {150, 220, 100});
  DrawCube(c, {470, 140}, 0.6, {130, 200, 80});
  DrawCube(c, {300, 330}, 0.8, {160, 230, 110});
  testing::AddGaussianNoise(c, 2.0, /*seed=*/9);
  std::array<LowLevelFrame, 3> frames;
  RunLowLevelSerial(ViewOfMat(a), LowLevelOptions{}, frames[0]);
  RunLowLevelSerial(ViewOfMat(b), LowLevelOptions{}, frames[1]);
  RunLowLevelSerial(ViewOfMat(c), LowLevelOptions{}, frames[2]);
  const GestaltOptions options;
  constexpr int64_t kCycles = 40000;
  const auto run = [&](GestaltTree& tree, const LowLevelFrame& f) {
    AllocationCount count;
    tree.Prepare(f, options);  // the whole frame: grey levels, ellipses, arcs
    tree.Run(Budget::Cycles(kCycles));
    return count.count();
  };
  // What the three frames need, from a tree that grew on them.
  GestaltCapacity need;
  {
    GestaltTree scratch;
    GestaltCapacity previous;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      run(scratch, frames[k]);
      const GestaltCapacity used = scratch.Used();
      const GestaltCounts n = scratch.counts();
      ASSERT_GT(n.cubes, 0u) << "frame " << k;
      if (k > 0) {  // a new record in lines and hypotheses of every kind
        EXPECT_GT(used.grouping.lines, previous.grouping.lines) << "frame " << k;
        EXPECT_GT(used.grouping.l_junctions, previous.grouping.l_junctions) << "frame " << k;
        EXPECT_GT(used.grouping.line_end_links, previous.grouping.line_end_links) << "frame " << k;
        EXPECT_GT(used.closures, previous.closures) << "frame " << k;
        EXPECT_GT(used.rectangles, previous.rectangles) << "frame " << k;
      }
      need = k == 0 ? used : Max(need, used);
      previous = used;
    }
  }
  ASSERT_GT(need.flaps, 0u);
  {
    SCOPED_TRACE("without a reservation");
    GestaltTree tree;
    run(tree, frames[0]);
    EXPECT_GT(run(tree, frames[1]) + run(tree, frames[2]), 0) << "the frames need more room";
  }
  for (const bool defaults : {false, true}) {
    SCOPED_TRACE(defaults ? "GestaltCapacity{}" : "what the frames need");
    GestaltTree tree;
    tree.Reserve(defaults ? GestaltCapacity{} : need);
    run(tree, frames[0]);
    EXPECT_EQ(run(tree, frames[1]), 0) << "more than frame 0";
    EXPECT_EQ(run(tree, frames[2]), 0) << "more than frames 0 and 1";
    EXPECT_EQ(run(tree, frames[0]), 0) << "back to fewer";
  }
}

// The results do not depend on the room: a reserved tree finds what a growing one finds.
TEST(GestaltTree, ReserveChangesNoResult) {
  cv::Mat scene = testing::RandomPolygonScene(kVga, 30, /*seed=*/11, /*margin=*/0);
  DrawCube(scene, {300, 330}, 0.8, {160, 230, 110});
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(scene), LowLevelOptions{}, frame);
  const GestaltOptions options;
  GestaltTree plain, reserved;
  reserved.Reserve(GestaltCapacity{});
  for (GestaltTree* t : {&plain, &reserved}) {
    t->Prepare(frame.lines(), frame.segments(), frame.summary(), options);
    t->Run(Budget::Cycles(30000));
  }
  const LineGrouper& p = plain.grouper();
  const LineGrouper& r = reserved.grouper();
  EXPECT_EQ(p.lines().Size(), r.lines().Size());
  EXPECT_EQ(p.l_junctions().Size(), r.l_junctions().Size());
  EXPECT_EQ(p.collinearities().Size(), r.collinearities().Size());
  EXPECT_EQ(p.t_junctions().Size(), r.t_junctions().Size());
  for (uint32_t k = 0; k < std::min(p.l_junctions().Size(), r.l_junctions().Size()); ++k) {
    EXPECT_EQ(p.l_junctions().x(LJunctionId(k)), r.l_junctions().x(LJunctionId(k)));
  }
  const GestaltCounts n = plain.counts(), m = reserved.counts();
  EXPECT_EQ(n.closures, m.closures);
  EXPECT_EQ(n.rectangles, m.rectangles);
  EXPECT_EQ(n.flaps, m.flaps);
  EXPECT_EQ(n.cubes, m.cubes);
  EXPECT_EQ(n.closure_searches, m.closure_searches);
  for (uint32_t k = 0; k < std::min(n.cubes, m.cubes); ++k) {
    EXPECT_EQ(plain.cubes().sig(CubeId(k)), reserved.cubes().sig(CubeId(k)));
  }
}

// The same on real frames, whose closure paths and corner lists are longer and more varied
// than a drawn scene's (a scratch buffer that swapped capacities with another was caught here).
TEST(GestaltTree, SecondRunOnRealFramesAllocatesNothing) {
  const auto dir = testing::SharedPath("data/synth/playground");
  if (!dir) GTEST_SKIP() << "shared data/synth/playground not present";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(*dir)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  files.resize(std::min<std::size_t>(files.size(), 3));
  ASSERT_FALSE(files.empty());
  LowLevelFrame frame;
  GestaltTree tree;
  const GestaltOptions options;
  for (const auto& file : files) {
    const cv::Mat colour = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(colour.empty()) << file;
    cv::Mat gray;
    cv::cvtColor(colour, gray, cv::COLOR_BGR2GRAY);
    RunLowLevelSerial(ViewOfMat(gray), LowLevelOptions{}, frame);
    tree.Prepare(frame, options);
    tree.Run(Budget::Cycles(35000));
    AllocationCount again;
    tree.Prepare(frame, options);
    tree.Run(Budget::Cycles(35000));
    EXPECT_EQ(again.count(), 0) << file.filename();
  }
}

}  // namespace
}  // namespace gestalt
