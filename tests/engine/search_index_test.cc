// Tests of the search lines (engine/search_lines.h) and of the bitset-bin SearchLineIndex
// (engine/search_index.h). The index is tested differentially: the search lines that
// LineGrouper::Prepare registers on real frames grow in a seeded random order, every pixel is
// drawn into both the index and the plain per-pixel VoteImage (tests/support/vote_image.h),
// and both must report the same hits at every pixel.
#include "engine/search_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "engine/line_grouping.h"
#include "engine/low_level.h"
#include "engine/search_lines.h"
#include "tests/support/shared_data.h"
#include "tests/support/synthetic_images.h"
#include "tests/support/vote_image.h"

namespace gestalt {
namespace {

using testing::ViewOfMat;
using testing::VoteImage;

constexpr int kAllKinds[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
static_assert(std::size(kAllKinds) == kSearchKinds);

SearchKind Kind(int k) { return static_cast<SearchKind>(k); }

// --- SearchKind helpers and Admissible ---

TEST(SearchKind, EndsTangentsAndNormals) {
  EXPECT_EQ(EndOf(SearchKind::kEdge), 0);
  EXPECT_EQ(EndOf(SearchKind::kTangentStart), 0);
  EXPECT_EQ(EndOf(SearchKind::kTangentEnd), 1);
  EXPECT_EQ(EndOf(SearchKind::kNormalLeftStart), 0);
  EXPECT_EQ(EndOf(SearchKind::kNormalLeftEnd), 1);
  EXPECT_EQ(EndOf(SearchKind::kNormalRightStart), 0);
  EXPECT_EQ(EndOf(SearchKind::kNormalRightEnd), 1);
  int tangents = 0, normals = 0;
  for (const int k : kAllKinds) {
    tangents += IsTangent(Kind(k)) ? 1 : 0;
    normals += IsNormal(Kind(k)) ? 1 : 0;
    EXPECT_FALSE(IsTangent(Kind(k)) && IsNormal(Kind(k)));
  }
  EXPECT_EQ(tangents, 2);
  EXPECT_EQ(normals, 4);
}

TEST(Admissible, IsSymmetric) {
  for (const int a : kAllKinds) {
    for (const int b : kAllKinds) {
      EXPECT_EQ(Admissible(Kind(a), Kind(b)), Admissible(Kind(b), Kind(a))) << a << ", " << b;
    }
  }
}

TEST(Admissible, TangentsMeetAnything) {
  for (const SearchKind t : {SearchKind::kTangentStart, SearchKind::kTangentEnd}) {
    for (const int b : kAllKinds) EXPECT_TRUE(Admissible(t, Kind(b))) << b;
  }
}

TEST(Admissible, NormalsAndEdgesDoNotMeetEachOther) {
  std::vector<SearchKind> normals_and_edge;
  for (const int k : kAllKinds) {
    if (IsNormal(Kind(k))) normals_and_edge.push_back(Kind(k));
  }
  ASSERT_EQ(normals_and_edge.size(), 4u);
  normals_and_edge.push_back(SearchKind::kEdge);
  // Normal-normal, edge-normal and edge-edge: none of the 25 ordered pairs.
  for (const SearchKind a : normals_and_edge) {
    for (const SearchKind b : normals_and_edge) {
      EXPECT_FALSE(Admissible(a, b)) << static_cast<int>(a) << ", " << static_cast<int>(b);
    }
  }
}

// --- SearchLineStore ---

void ExpectColumnsInSync(const SearchLineStore& store) {
  for (const std::size_t s : store.ColumnSizes()) EXPECT_EQ(s, store.Size());
}

TEST(SearchLineStore, AppendKeepsColumnsInSync) {
  SearchLineStore store;
  ExpectColumnsInSync(store);
  store.Reserve(4);
  for (uint32_t i = 0; i < 10; ++i) {
    const SearchLineId id =
        store.Append(OwnerType::kLine, i / 7, Kind(static_cast<int>(i % kSearchLinesPerLine)),
                     DenseLine::Make(static_cast<int32_t>(i), 0, 1, 2), static_cast<int32_t>(i));
    EXPECT_EQ(id.value, i);
    EXPECT_EQ(store.drawn(id), 0);
    EXPECT_EQ(store.limit(id), static_cast<int32_t>(i));
    EXPECT_EQ(store.CanGrow(id), i > 0);
    EXPECT_EQ(store.owner(id), i / 7);
    ExpectColumnsInSync(store);
  }
  store.set_drawn(SearchLineId(3), 3);
  EXPECT_FALSE(store.CanGrow(SearchLineId(3)));
  store.set_limit(SearchLineId(3), 5);
  EXPECT_TRUE(store.CanGrow(SearchLineId(3)));
  EXPECT_TRUE(store.Occupies(SearchLineId(3), 3, 0));
  ExpectColumnsInSync(store);
  store.Clear();
  EXPECT_EQ(store.Size(), 0u);
  ExpectColumnsInSync(store);
}

// --- differential test of SearchLineIndex against VoteImage ---

// Steps of the random growth per scene (each pixel of a step is compared).
constexpr int kGrowthSteps = 100000;

struct Scene {
  std::string name;
  cv::Mat gray;
};

LowLevelFrame Detect(const cv::Mat& gray) {
  LowLevelFrame frame;
  RunLowLevelSerial(ViewOfMat(gray), LowLevelOptions{}, frame);
  return frame;
}

struct DifferentialCounts {
  int64_t pixels = 0;  // pixels drawn and compared
  int64_t hits = 0;    // hits reported (by both)
  int64_t steps = 0;
};

// Records the edges of `lines` (their `drawn` steps, whole), then grows the other search lines
// in a seeded order of bursts, and compares the index with the vote image at every pixel.
DifferentialCounts CompareOnGrowth(SearchLineStore lines, int w, int h, uint64_t seed,
                                   int max_burst) {
  SearchLineIndex index;
  index.Prepare(w, h, lines.Size());
  VoteImage votes;
  votes.Prepare(w, h);

  // The edges E first, whole and without hits, as LineGrouper::Prepare records them.
  std::vector<SearchLineId> growable;
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const SearchLineId id(i);
    if (lines.kind(id) != SearchKind::kEdge) {
      EXPECT_EQ(lines.drawn(id), 0);
      if (lines.CanGrow(id)) growable.push_back(id);
      continue;
    }
    const DenseLine& line = lines.line(id);
    for (int32_t k = 0; k < lines.drawn(id); ++k) {
      int32_t xs[2], ys[2];
      const int n = line.StepPixels(k, xs, ys);
      for (int q = 0; q < n; ++q) {
        if (xs[q] >= 0 && ys[q] >= 0 && xs[q] < w && ys[q] < h) {
          index.Record(lines, id, xs[q], ys[q]);
          votes.Record(lines, id, xs[q], ys[q]);
        }
      }
    }
  }

  // Random growth: bursts of one search line at a time (so lines get long enough to cross),
  // clipped at the image border exactly as LineGrouper::Grow clips them.
  std::mt19937_64 rng(seed);
  DifferentialCounts counts;
  std::vector<SearchLineId> from_index, from_votes;
  while (counts.steps < kGrowthSteps && !growable.empty()) {
    const std::size_t pick =
        std::uniform_int_distribution<std::size_t>(0, growable.size() - 1)(rng);
    const SearchLineId id = growable[pick];
    const int burst = std::uniform_int_distribution<int>(1, max_burst)(rng);
    bool done = false;
    for (int b = 0; b < burst && !done && counts.steps < kGrowthSteps; ++b) {
      const int32_t k = lines.drawn(id);
      int32_t xs[2], ys[2];
      const int n = lines.line(id).StepPixels(k, xs, ys);
      const int32_t x = xs[n - 1], y = ys[n - 1];
      if (x < 0 || y < 0 || x >= w || y >= h) {
        lines.set_limit(id, k);
        done = true;
        break;
      }
      for (int q = 0; q < n; ++q) {
        from_index.clear();
        from_votes.clear();
        index.Draw(lines, id, xs[q], ys[q], [&](SearchLineId j) { from_index.push_back(j); });
        votes.Draw(lines, id, xs[q], ys[q], [&](SearchLineId j) { from_votes.push_back(j); });
        // Neither promises an order: compare as sets (the vote image never repeats a line).
        std::sort(from_index.begin(), from_index.end());
        std::sort(from_votes.begin(), from_votes.end());
        if (from_index != from_votes) {
          ADD_FAILURE() << "search line " << id.value << " step " << k << " pixel (" << xs[q]
                        << ", " << ys[q] << "): index " << from_index.size() << " hits, votes "
                        << from_votes.size();
          return counts;
        }
        for (const SearchLineId j : from_index) {
          // A hit is another owner's line, of an admissible kind, that has drawn the pixel.
          EXPECT_NE(lines.owner(j), lines.owner(id));
          EXPECT_TRUE(Admissible(lines.kind(id), lines.kind(j)));
          EXPECT_TRUE(lines.Occupies(j, xs[q], ys[q]));
        }
        ++counts.pixels;
        counts.hits += static_cast<int64_t>(from_index.size());
      }
      lines.set_drawn(id, k + 1);
      ++counts.steps;
      done = !lines.CanGrow(id);
    }
    if (!lines.CanGrow(id)) {
      growable[pick] = growable.back();
      growable.pop_back();
    }
  }
  for (const std::size_t s : lines.ColumnSizes()) EXPECT_EQ(s, lines.Size());
  return counts;
}

// The search lines that LineGrouper::Prepare registers for `gray`, grown in a seeded order.
DifferentialCounts RunDifferential(const cv::Mat& gray, uint64_t seed) {
  const LowLevelFrame frame = Detect(gray);
  LineGrouper grouper;
  grouper.Prepare(frame.lines(), frame.segments(), frame.summary(), LineGroupingOptions{});
  const SearchLineStore& lines = grouper.search_lines();
  EXPECT_EQ(lines.Size(), kSearchLinesPerLine * frame.lines().Size());
  for (const std::size_t s : lines.ColumnSizes()) EXPECT_EQ(s, lines.Size());
  return CompareOnGrowth(lines, gray.cols, gray.rows, seed, /*max_burst=*/48);
}

void ExpectSameHits(const Scene& scene) {
  SCOPED_TRACE(scene.name);
  ASSERT_FALSE(scene.gray.empty());
  for (const uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const DifferentialCounts c = RunDifferential(scene.gray, seed);
    // Not vacuous: thousands of steps, and the growing lines do cross.
    EXPECT_GE(c.steps, 1000) << "too few search lines grew";
    EXPECT_GT(c.hits, 0);
  }
}

TEST(SearchLineIndex, SameHitsAsTheVoteImageOnSyntheticScenes) {
  // Sizes not a multiple of the 16 px cell, noise, and margins 0 (shapes touch the border).
  const std::vector<std::pair<cv::Size, uint64_t>> cases = {
      {cv::Size(640, 480), 11}, {cv::Size(333, 251), 12}, {cv::Size(200, 517), 13}};
  for (const auto& [size, seed] : cases) {
    cv::Mat gray = testing::RandomPolygonScene(size, 40, seed, 0);
    if (seed % 2 == 0) testing::AddGaussianNoise(gray, 4.0, seed);
    ExpectSameHits({"scene " + std::to_string(seed), gray});
  }
}

std::vector<Scene> SharedImages(const std::string& folder, const std::string& ext, int count) {
  std::vector<Scene> out;
  const auto dir = testing::SharedPath(folder);
  if (!dir) return out;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(*dir)) {
    if (entry.path().extension() == ext) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    if (static_cast<int>(out.size()) == count) break;
    cv::Mat gray = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    if (!gray.empty()) out.push_back({f.filename().string(), gray});
  }
  return out;
}

TEST(SearchLineIndex, SameHitsAsTheVoteImageOnYorkUrbanPhotos) {
  const std::vector<Scene> scenes = SharedImages("data/york_urban/images", ".jpg", 3);
  if (scenes.empty()) GTEST_SKIP() << "data/york_urban/images not in GESTALT_SHARED_DIR";
  for (const Scene& s : scenes) ExpectSameHits(s);
}

TEST(SearchLineIndex, SameHitsAsTheVoteImageOnSynthRenders) {
  const std::vector<Scene> scenes = SharedImages("data/synth/clutter", ".jpg", 3);
  if (scenes.empty()) GTEST_SKIP() << "data/synth/clutter not in GESTALT_SHARED_DIR";
  for (const Scene& s : scenes) ExpectSameHits(s);
}

TEST(SearchLineIndex, SameHitsAsTheVoteImageInCrowdedCells) {
  // Hundreds of lines of random owners, kinds and directions start in or near one 16 x 16 px
  // cell and cross each other there, far more lines per cell than real frames usually have.
  for (const uint64_t seed : {3u, 4u, 5u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    constexpr int kW = 150, kH = 110;
    std::uniform_int_distribution<int32_t> near(40, 60), comp(-1024, 1024), kind(0, 6),
        owner(0, 120), length(5, 200);
    SearchLineStore lines;
    for (int i = 0; i < 600; ++i) {
      int32_t dx = 0, dy = 0;
      while (dx == 0 && dy == 0) {
        dx = comp(rng);
        dy = comp(rng);
      }
      const SearchKind k = Kind(kind(rng));
      const SearchLineId id =
          lines.Append(OwnerType::kLine, static_cast<uint32_t>(owner(rng)), k,
                       DenseLine::Make(near(rng), near(rng), dx, dy), length(rng));
      if (k == SearchKind::kEdge) lines.set_drawn(id, lines.limit(id));
    }
    const DifferentialCounts c = CompareOnGrowth(lines, kW, kH, seed, /*max_burst=*/6);
    EXPECT_GT(c.steps, 10000);
    EXPECT_GT(c.hits, 10000);
  }
}

TEST(SearchLineIndex, ReportsOnlyOtherOwnersAdmissibleKindsThatDrewThePixel) {
  // Hand-made: owner 0's edge along row 5, owner 1's tangent and normal down column 8, and
  // owner 0's own tangent over the same pixel.
  SearchLineStore lines;
  const SearchLineId edge =
      lines.Append(OwnerType::kLine, 0, SearchKind::kEdge, DenseLine::Make(0, 5, 1, 0), 20);
  const SearchLineId own =
      lines.Append(OwnerType::kLine, 0, SearchKind::kTangentEnd, DenseLine::Make(8, 0, 0, 1), 20);
  const SearchLineId tangent =
      lines.Append(OwnerType::kLine, 1, SearchKind::kTangentStart, DenseLine::Make(8, 0, 0, 1), 20);
  const SearchLineId normal = lines.Append(OwnerType::kLine, 1, SearchKind::kNormalLeftStart,
                                           DenseLine::Make(8, 0, 0, 1), 20);
  SearchLineIndex index;
  index.Prepare(40, 30, lines.Size());
  for (int32_t x = 0; x < 20; ++x) index.Record(lines, edge, x, 5);
  lines.set_drawn(edge, 20);
  std::vector<SearchLineId> hits;
  const auto collect = [&](SearchLineId j) { hits.push_back(j); };
  for (int32_t y = 0; y <= 5; ++y) {
    index.Draw(lines, normal, 8, y, collect);  // normal x edge: not admissible
    lines.set_drawn(normal, y + 1);
  }
  EXPECT_TRUE(hits.empty());
  for (int32_t y = 0; y <= 5; ++y) {
    index.Draw(lines, own, 8, y, collect);  // other owner's normal: yes; own edge: no
    lines.set_drawn(own, y + 1);
  }
  EXPECT_EQ(hits, std::vector<SearchLineId>(6, normal));
  hits.clear();
  for (int32_t y = 0; y <= 4; ++y) {
    index.Draw(lines, tangent, 8, y, collect);
    lines.set_drawn(tangent, y + 1);
  }
  // Owner 1's tangent meets owner 0's tangent at every pixel; its own normal never.
  EXPECT_EQ(hits.size(), 5u);
  for (const SearchLineId j : hits) EXPECT_EQ(j, own);
  hits.clear();
  index.Draw(lines, tangent, 8, 5, collect);  // the edge's pixel: the edge and the tangent
  std::sort(hits.begin(), hits.end());
  EXPECT_EQ(hits, (std::vector<SearchLineId>{edge, own}));
  hits.clear();
  // A pixel in the same 16 px cell that nobody drew: the bin holds candidates, the exact test
  // rejects them.
  index.Draw(lines, tangent, 9, 3, collect);
  EXPECT_TRUE(hits.empty());
}

TEST(SearchLineIndex, PrepareEmptiesAndKeepsMemoryForTheSameSize) {
  SearchLineStore lines;
  const SearchLineId a =
      lines.Append(OwnerType::kLine, 0, SearchKind::kTangentEnd, DenseLine::Make(0, 0, 1, 0), 10);
  const SearchLineId b =
      lines.Append(OwnerType::kLine, 1, SearchKind::kTangentStart, DenseLine::Make(0, 0, 1, 0), 10);
  SearchLineIndex index;
  index.Prepare(100, 50, 200);
  const std::size_t bytes = index.MemoryBytes();
  EXPECT_GT(bytes, 0u);
  index.Draw(lines, a, 0, 0, [](SearchLineId) {});
  lines.set_drawn(a, 1);
  index.Prepare(100, 50, 200);
  EXPECT_EQ(index.MemoryBytes(), bytes);
  int hits = 0;
  index.Draw(lines, b, 0, 0, [&](SearchLineId) { ++hits; });
  EXPECT_EQ(hits, 0) << "Prepare must forget what was drawn";
}

}  // namespace
}  // namespace gestalt
