// Growth steps per second of the search-line index against the plain per-pixel vote image of
// the original system (tests/support/vote_image.h), on the same search lines and the same
// seeded sequence of growth steps, plus the whole anytime loop.
//
//   BM_SearchIndex_Bitset/<input>/<W>x<H>      engine SearchLineIndex (bitset bins)
//   BM_SearchIndex_VoteImage/<input>/<W>x<H>   the reference: per-pixel linked lists
//   BM_SearchIndex_LoopOnly/<input>/<W>x<H>    the replay loop with no index (the floor)
//   BM_LineGrouping_Cycles/<input>/<W>x<H>     LineGrouper::Prepare + Run(Cycles(kCycles))
//
// Items are growth steps (pixels drawn); "bytes" is the index memory for the frame, "hits"
// the intersections found per iteration (equal for both indexes: the differential test).
// Each iteration replays kSteps steps from an empty index (clearing it is included).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "engine/line_grouping.h"
#include "engine/low_level.h"
#include "engine/search_index.h"
#include "tests/support/vote_image.h"

namespace gestalt {
namespace {

constexpr int kSteps = 100000;      // growth steps replayed per iteration
constexpr int64_t kCycles = 20000;  // cycles of the whole loop per iteration

// One frame's search lines and a seeded sequence of (search line, pixel) draws.
struct Replay {
  int width = 0, height = 0;
  SearchLineStore lines;  // as registered by LineGrouper::Prepare (edges drawn)
  struct Draw {
    SearchLineId id;
    int32_t x, y;
    int32_t drawn_after;  // the line's drawn count once this step is done
  };
  std::vector<Draw> draws;
};

Replay MakeReplay(const cv::Mat& image) {
  LowLevelFrame frame;
  RunLowLevelSerial(bench::GreyView(image), LowLevelOptions{}, frame);
  LineGrouper grouper;
  grouper.Prepare(frame.lines(), frame.segments(), frame.summary(), LineGroupingOptions{});
  Replay r;
  r.width = image.cols;
  r.height = image.rows;
  r.lines = grouper.search_lines();
  SearchLineStore state = r.lines;
  std::vector<uint32_t> growable;
  for (uint32_t i = 0; i < state.Size(); ++i) {
    if (state.kind(SearchLineId(i)) != SearchKind::kEdge) growable.push_back(i);
  }
  uint64_t rng = 0x9E3779B97F4A7C15ull;
  while (static_cast<int>(r.draws.size()) < kSteps && !growable.empty()) {
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    const std::size_t pick = static_cast<std::size_t>((rng >> 33) % growable.size());
    const SearchLineId id(growable[pick]);
    const int32_t k = state.drawn(id);
    int32_t xs[2], ys[2];
    const int n = state.line(id).StepPixels(k, xs, ys);
    if (k >= state.limit(id) || xs[n - 1] < 0 || ys[n - 1] < 0 || xs[n - 1] >= r.width ||
        ys[n - 1] >= r.height) {
      growable[pick] = growable.back();
      growable.pop_back();
      continue;
    }
    state.set_drawn(id, k + 1);
    for (int q = 0; q < n; ++q) r.draws.push_back({id, xs[q], ys[q], k + 1});
  }
  return r;
}

// Records every edge's pixels (drawn whole at registration).
template <typename Index>
void RecordEdges(const SearchLineStore& lines, int width, int height, Index& index) {
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const SearchLineId id(i);
    if (lines.kind(id) != SearchKind::kEdge) continue;
    for (int32_t k = 0; k < lines.drawn(id); ++k) {
      int32_t xs[2], ys[2];
      const int n = lines.line(id).StepPixels(k, xs, ys);
      for (int q = 0; q < n; ++q) {
        if (xs[q] >= 0 && ys[q] >= 0 && xs[q] < width && ys[q] < height) {
          index.Record(lines, id, xs[q], ys[q]);
        }
      }
    }
  }
}

template <typename Index, typename PrepareFn>
void RunReplay(benchmark::State& state, const std::vector<Replay>& replays, PrepareFn prepare) {
  Index index;
  std::size_t r = 0;
  int64_t steps = 0, hits = 0, iterations = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const Replay& replay = replays[r];
    SearchLineStore lines = replay.lines;  // drawn counts advance as in the real loop
    prepare(index, replay);
    RecordEdges(lines, replay.width, replay.height, index);
    for (const Replay::Draw& d : replay.draws) {
      index.Draw(lines, d.id, d.x, d.y, [&](SearchLineId) { ++hits; });
      lines.set_drawn(d.id, d.drawn_after);
    }
    steps += static_cast<int64_t>(replay.draws.size());
    bytes = std::max(bytes, index.MemoryBytes());
    ++iterations;
    r = (r + 1) % replays.size();
  }
  state.SetItemsProcessed(steps);
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["hits"] = static_cast<double>(hits) / static_cast<double>(iterations);
}

void BM_SearchIndex_Bitset(benchmark::State& state, const std::vector<Replay>& replays) {
  RunReplay<SearchLineIndex>(state, replays, [](SearchLineIndex& index, const Replay& r) {
    index.Prepare(r.width, r.height, r.lines.Size());
  });
}

void BM_SearchIndex_VoteImage(benchmark::State& state, const std::vector<Replay>& replays) {
  RunReplay<testing::VoteImage>(state, replays, [](testing::VoteImage& index, const Replay& r) {
    index.Prepare(r.width, r.height);
  });
}

// The floor: the same replay loop with an index that does nothing (no hits). No index can run
// faster than this; it bounds what a ratio against the vote image can reach.
struct NullIndex {
  template <typename OnHit>
  void Draw(const SearchLineStore&, SearchLineId id, int32_t x, int32_t y, OnHit&&) {
    benchmark::DoNotOptimize(id);
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(y);
  }
  void Record(const SearchLineStore&, SearchLineId id, int32_t x, int32_t y) {
    benchmark::DoNotOptimize(id);
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(y);
  }
  std::size_t MemoryBytes() const { return 0; }
};

void BM_SearchIndex_LoopOnly(benchmark::State& state, const std::vector<Replay>& replays) {
  RunReplay<NullIndex>(state, replays, [](NullIndex&, const Replay&) {});
}

void BM_LineGrouping_Cycles(benchmark::State& state, const std::vector<cv::Mat>& images) {
  std::vector<LowLevelFrame> frames(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    RunLowLevelSerial(bench::GreyView(images[i]), LowLevelOptions{}, frames[i]);
  }
  LineGrouper grouper;
  std::size_t i = 0;
  int64_t cycles = 0, steps = 0;
  for (auto _ : state) {
    const LowLevelFrame& f = frames[i];
    grouper.Prepare(f.lines(), f.segments(), f.summary(), LineGroupingOptions{});
    const LineGroupingSummary& s = grouper.Run(Budget::Cycles(kCycles));
    cycles += s.cycles;
    steps += s.steps;
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(cycles);
  state.counters["steps"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    std::vector<Replay> replays;
    for (const cv::Mat& m : set.images) replays.push_back(MakeReplay(m));
    benchmark::RegisterBenchmark(("BM_SearchIndex_Bitset" + suffix).c_str(), BM_SearchIndex_Bitset,
                                 replays);
    benchmark::RegisterBenchmark(("BM_SearchIndex_VoteImage" + suffix).c_str(),
                                 BM_SearchIndex_VoteImage, replays);
    benchmark::RegisterBenchmark(("BM_SearchIndex_LoopOnly" + suffix).c_str(),
                                 BM_SearchIndex_LoopOnly, replays);
    benchmark::RegisterBenchmark(("BM_LineGrouping_Cycles" + suffix).c_str(),
                                 BM_LineGrouping_Cycles, set.images);
  });
}
}  // namespace bench
}  // namespace gestalt
