// Throughput of the arc kernels (kernels/arcs.h) and of the moment-based ellipse fit
// (kernels/conic_fit.h) that groups arcs.
//
//   BM_CutArcs/<input>/<W>x<H>   CutArcs on every edge segment of one image, as
//                                LowLevelFrame::CutArcChunk cuts them (same skip of short
//                                segments, same per-segment seeds), in edgels/s
//   BM_CutArcs_Circle/1000       CutArcs on one chain of 1000 edgels sampled along a circle of
//                                radius 1000 / 2 pi px with Gaussian noise of 0.3 px (seeded),
//                                in edgels/s; needs no shared data
//   BM_FitEllipseMoments/arcs:3  FitEllipseMoments of the summed moments of 3 arcs (40 noisy
//                                edgels each, moments computed before timing) on a 100 x 40
//                                ellipse, in fits/s
//   BM_FitEllipseDirect_Arcs/arcs:3
//                                FitEllipseDirect on the edgels of the same 3 arcs, in fits/s
//                                (what a group's fit would cost without the moments)
//
// The segments come from RunLowLevelSerial with default options, computed before timing; the
// "arcs" counter is the mean number of arcs per image (checked against RunLowLevelSerial's
// arcs: the benchmark is skipped with an error when they differ). Every iteration clears the
// arc marks first (CutArcs needs them zero), a memset of one byte per edgel. Inputs rotate over
// bench::kRotation images per set (bench/support/bench_inputs.h), the synthetic inputs over a
// few seeded sets.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "engine/low_level.h"
#include "engine/segments.h"
#include "kernels/arcs.h"
#include "kernels/conic_fit.h"

namespace gestalt {
namespace {

// engine/low_level.cc: each segment's RANSAC stream is seeded from the reference's seed and
// the segment index.
constexpr uint64_t kArcSeed = 2407771;
uint64_t SegmentSeed(uint32_t s) { return kArcSeed * 0x9E3779B97F4A7C15ull + s; }

// The edge segments of one image and the arc marks CutArcs writes.
struct ArcCase {
  EdgeSegmentStore segments;
  std::vector<uint8_t> marks;  // per edgel
  uint32_t arcs = 0;           // ArcStore::Size() of RunLowLevelSerial
};

std::vector<ArcCase> PrepareCases(const std::vector<cv::Mat>& images,
                                  const LowLevelOptions& options) {
  LowLevelFrame frame;
  std::vector<ArcCase> cases;
  for (const cv::Mat& m : images) {
    RunLowLevelSerial(bench::GreyView(m), options, frame);
    ArcCase c;
    c.segments = frame.segments();
    c.marks.assign(c.segments.EdgelCount(), 0);
    c.arcs = frame.arcs().Size();
    cases.push_back(std::move(c));
  }
  return cases;
}

// CutArcs on every segment of `c`, as LowLevelFrame::CutArcChunk; returns the number of arcs.
int CutAllArcs(ArcCase& c, const ArcFitOptions& options) {
  std::fill(c.marks.begin(), c.marks.end(), uint8_t{0});
  const std::span<uint8_t> marks(c.marks);
  const auto min_edgels = static_cast<uint32_t>(options.min_edgels);
  int arcs = 0;
  for (uint32_t s = 0; s < c.segments.Size(); ++s) {
    const SegmentId id(s);
    if (c.segments.EdgelCount(id) < min_edgels) continue;
    arcs += CutArcs(c.segments.x(id), c.segments.y(id), options, SegmentSeed(s),
                    marks.subspan(c.segments.Begin(id), c.segments.EdgelCount(id)));
  }
  return arcs;
}

void BM_CutArcs(benchmark::State& state, const std::vector<cv::Mat>& images) {
  const LowLevelOptions options;
  std::vector<ArcCase> cases = PrepareCases(images, options);
  double arcs = 0;
  for (ArcCase& c : cases) {  // also a warm-up
    const int n = CutAllArcs(c, options.arcs);
    if (n != static_cast<int>(c.arcs)) {
      state.SkipWithError("CutArcs here differs from RunLowLevelSerial's CutArcChunk");
      return;
    }
    arcs += n;
  }
  state.counters["arcs"] = arcs / static_cast<double>(cases.size());
  int64_t edgels = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    ArcCase& c = cases[i];
    benchmark::DoNotOptimize(CutAllArcs(c, options.arcs));
    benchmark::ClobberMemory();
    edgels += c.segments.EdgelCount();
    i = (i + 1) % cases.size();
  }
  state.SetItemsProcessed(edgels);
}

void BM_CutArcs_Circle(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  const double radius = n / (2 * std::numbers::pi);  // edgels about 1 px apart
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<float> xs, ys;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    xs.push_back(static_cast<float>(320 + radius * std::cos(t) + noise(rng)));
    ys.push_back(static_cast<float>(240 + radius * std::sin(t) + noise(rng)));
  }
  const ArcFitOptions options;
  std::vector<uint8_t> marks(static_cast<std::size_t>(n));
  int arcs = 0;
  for (auto _ : state) {
    std::fill(marks.begin(), marks.end(), uint8_t{0});
    arcs = CutArcs(xs, ys, options, SegmentSeed(0), marks);
    benchmark::DoNotOptimize(arcs);
    benchmark::ClobberMemory();
  }
  state.counters["arcs"] = arcs;
  state.SetItemsProcessed(state.iterations() * n);
}

// A group of arcs on one ellipse: their edgels and, per arc, the moments of its edgels.
constexpr int kGroupSets = 8;
constexpr int kEdgelsPerArc = 40;

struct ArcGroup {
  std::vector<float> x, y;            // all edgels of the group
  std::vector<ConicMoments> moments;  // per arc
};

// The frame engine/ellipses.cc fits in, for a 640 x 480 image.
constexpr MomentFrame kFrame{320.0, 240.0, 2.0 / 640.0};

std::vector<ArcGroup> MakeGroups(int arcs) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<ArcGroup> groups(kGroupSets);
  for (int s = 0; s < kGroupSets; ++s) {
    const double angle = 0.3 * s;
    const double ca = std::cos(angle), sa = std::sin(angle);
    ArcGroup& g = groups[static_cast<std::size_t>(s)];
    for (int k = 0; k < arcs; ++k) {
      // Arcs spread around the ellipse, each 0.8 rad of parameter with gaps between.
      const double t0 = 2 * std::numbers::pi * k / arcs;
      ConicMoments m;
      for (int i = 0; i < kEdgelsPerArc; ++i) {
        const double t = t0 + 0.8 * i / (kEdgelsPerArc - 1);
        const double u = 100 * std::cos(t), v = 40 * std::sin(t);
        const auto px = static_cast<float>(320 + ca * u - sa * v + noise(rng));
        const auto py = static_cast<float>(240 + sa * u + ca * v + noise(rng));
        g.x.push_back(px);
        g.y.push_back(py);
        m.Add(kFrame, px, py);
      }
      g.moments.push_back(m);
    }
  }
  return groups;
}

// Sums the arcs' moments (as the greedy growth extends a group) and fits.
void BM_FitEllipseMoments(benchmark::State& state) {
  const std::vector<ArcGroup> groups = MakeGroups(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    const ArcGroup& g = groups[i];
    ConicMoments sum = g.moments.front();
    for (std::size_t k = 1; k < g.moments.size(); ++k) sum.Add(g.moments[k]);
    Ellipse e;
    const bool ok = FitEllipseMoments(sum, kFrame, e);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(e);
    i = (i + 1) % groups.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FitEllipseDirect_Arcs(benchmark::State& state) {
  const std::vector<ArcGroup> groups = MakeGroups(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    const ArcGroup& g = groups[i];
    Ellipse e;
    const bool ok = FitEllipseDirect(g.x, g.y, e);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(e);
    i = (i + 1) % groups.size();
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    benchmark::RegisterBenchmark(("BM_CutArcs" + suffix).c_str(), BM_CutArcs, set.images);
  });
  benchmark::RegisterBenchmark("BM_CutArcs_Circle", BM_CutArcs_Circle)->Arg(1000);
  benchmark::RegisterBenchmark("BM_FitEllipseMoments", BM_FitEllipseMoments)
      ->ArgName("arcs")
      ->Arg(3);
  benchmark::RegisterBenchmark("BM_FitEllipseDirect_Arcs", BM_FitEllipseDirect_Arcs)
      ->ArgName("arcs")
      ->Arg(3);
}
}  // namespace bench
}  // namespace gestalt
