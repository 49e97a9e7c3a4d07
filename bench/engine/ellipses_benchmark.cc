// Throughput of the ellipse stage (engine/ellipses.h) and of the low-level stage's two
// branches after edge linking (engine/low_level.h), one frame per iteration.
//
//   BM_EllipseFinder/<input>/<W>x<H>               EllipseFinder::Run on the arcs of one image,
//                                                  in arcs/s
//   BM_CurveBranch/<input>/<W>x<H>/threads:N       CutArcChunk, CollectArcs, FitArcChunk,
//                                                  FindEllipses, in frames/s
//   BM_LineBranch/<input>/<W>x<H>/threads:N        SplitChainChunk, CollectPieces,
//                                                  FitLineChunk, FinishLines, in frames/s
//   BM_EllipseVerdicts/<input>/<W>x<H>/shading:S   GestaltTree::JudgeEllipses after 35,000
//                                                  cycles, in frames/s; S = 0: the shading
//                                                  test off, 1: on (the default)
//
// BM_EllipseFinder's segments, arcs, edge map and edgel noise come from RunLowLevelSerial with
// default options, computed before timing; one EllipseFinder and EllipseStore are reused, as
// by LowLevelFrame. The branches run the phase calls of pipeline/low_level_stage.cc inside
// Executor::Run, each chunk loop an Executor::For, N = 1, 2 (wall-clock time); each branch is
// timed alone. The phases before a branch run untimed before every iteration (the arc marks
// are cleared only by LinkEdges): gradient, suppression and linking, and for the curve branch
// also the line branch, whose FinishLines measures the edgel noise FindEllipses reads.
// Counters: "arcs", "ellipses", "lines" are the mean numbers per image. Every benchmark first
// checks that it finds the ellipses (or lines) RunLowLevelSerial finds, and is skipped with an
// error when it does not (it would no longer time the stage's work). BM_EllipseVerdicts runs
// the low-level stage and the Gestalt loop of every image untimed first; counter "measured":
// the mean number of ellipses the shading test measured per frame. Inputs rotate over
// bench::kRotation images per set (bench/support/bench_inputs.h).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "engine/arcs.h"
#include "engine/ellipse_verdicts.h"
#include "engine/ellipses.h"
#include "engine/gestalt_tree.h"
#include "engine/low_level.h"
#include "engine/segments.h"
#include "pipeline/executor.h"

namespace gestalt {
namespace {

// The inputs of EllipseFinder::Run for one image, copied out of its LowLevelFrame.
struct EllipseCase {
  EdgeSegmentStore segments;
  ArcStore arcs;
  LineStore lines;
  float noise_px = 0;     // LowLevelSummary::edgel_noise_px
  uint32_t ellipses = 0;  // EllipseStore::Size() of RunLowLevelSerial
  int width = 0, height = 0;
  std::vector<uint8_t> state;
  std::vector<int16_t> gx, gy;
  EdgeMapView edges() const {
    return {width, height, state.data(), gx.data(), gy.data(), nullptr, gx.data(), gy.data()};
  }
};

std::vector<EllipseCase> PrepareCases(const std::vector<cv::Mat>& images,
                                      const LowLevelOptions& options, double& mean_ellipses) {
  LowLevelFrame frame;
  std::vector<EllipseCase> cases;
  mean_ellipses = 0;
  for (const cv::Mat& m : images) {
    RunLowLevelSerial(bench::GreyView(m), options, frame);
    mean_ellipses += frame.summary().ellipses.ellipses;
    EllipseCase c;
    c.segments = frame.segments();
    c.arcs = frame.arcs();
    c.lines = frame.lines();
    c.noise_px = frame.summary().edgel_noise_px;
    c.ellipses = frame.ellipses().Size();
    const EdgeMapView e = frame.edge_map();
    const std::size_t pixels = static_cast<std::size_t>(e.width) * e.height;
    c.width = e.width;
    c.height = e.height;
    c.state.assign(e.state, e.state + pixels);
    c.gx.assign(e.gx, e.gx + pixels);
    c.gy.assign(e.gy, e.gy + pixels);
    cases.push_back(std::move(c));
  }
  mean_ellipses /= static_cast<double>(images.size());
  return cases;
}

void BM_EllipseFinder(benchmark::State& state, const std::vector<cv::Mat>& images) {
  const LowLevelOptions options;
  double mean_ellipses = 0;
  const std::vector<EllipseCase> cases = PrepareCases(images, options, mean_ellipses);
  double mean_arcs = 0;
  for (const EllipseCase& c : cases) mean_arcs += c.arcs.Size();
  state.counters["arcs"] = mean_arcs / static_cast<double>(cases.size());
  state.counters["ellipses"] = mean_ellipses;
  EllipseFinder finder;
  EllipseStore out;
  for (const EllipseCase& c : cases) {  // also a warm-up
    finder.Run(c.segments, c.arcs, c.lines, c.edges(), c.noise_px, options.lines.split_tolerance_px,
               options.ellipses, out);
    if (out.Size() != c.ellipses) {
      state.SkipWithError("EllipseFinder::Run differs from RunLowLevelSerial's FindEllipses");
      return;
    }
  }
  int64_t arcs = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const EllipseCase& c = cases[i];
    finder.Run(c.segments, c.arcs, c.lines, c.edges(), c.noise_px, options.lines.split_tolerance_px,
               options.ellipses, out);
    benchmark::DoNotOptimize(out.Size());
    arcs += c.arcs.Size();
    i = (i + 1) % cases.size();
  }
  state.SetItemsProcessed(arcs);
}

// The phases up to LinkEdges().
void RunFront(const cv::Mat& image, const LowLevelOptions& options, LowLevelFrame& frame) {
  const ImageView<const uint8_t> gray = bench::GreyView(image);
  frame.Prepare(gray.width, gray.height);
  for (int b = 0; b < frame.BandCount(); ++b) frame.GradientBand(gray, options, b);
  for (int b = 0; b < frame.BandCount(); ++b) frame.SuppressBand(options, b);
  frame.LinkEdges(options);
}

void RunLineBranch(const LowLevelOptions& options, const Executor& executor, LowLevelFrame& frame) {
  executor.For(frame.ChainChunkCount(), [&](int c) { frame.SplitChainChunk(options, c); });
  frame.CollectPieces(options);
  executor.For(frame.LineChunkCount(), [&](int c) { frame.FitLineChunk(c); });
  frame.FinishLines(options);
}

// FindEllipses reads the edgel noise of FinishLines.
void RunCurveBranch(const LowLevelOptions& options, const Executor& executor,
                    LowLevelFrame& frame) {
  executor.For(frame.ChainChunkCount(), [&](int c) { frame.CutArcChunk(options, c); });
  frame.CollectArcs(options);
  executor.For(frame.ArcChunkCount(), [&](int c) { frame.FitArcChunk(c); });
  frame.FindEllipses(options);
}

// The frame as a branch finds it: after LinkEdges, and for the curves after the lines too.
template <bool kCurves>
void RunBefore(const cv::Mat& image, const LowLevelOptions& options, const Executor& serial,
               LowLevelFrame& frame) {
  RunFront(image, options, frame);
  if constexpr (kCurves) RunLineBranch(options, serial, frame);
}

template <bool kCurves>
void RunBranch(const LowLevelOptions& options, const Executor& executor, LowLevelFrame& frame) {
  executor.Run([&] {
    if constexpr (kCurves) {
      RunCurveBranch(options, executor, frame);
    } else {
      RunLineBranch(options, executor, frame);
    }
  });
}

// What the branch finds: ellipses or lines.
template <bool kCurves>
uint32_t Found(const LowLevelFrame& frame) {
  return kCurves ? frame.ellipses().Size() : frame.lines().Size();
}

template <bool kCurves>
void BM_Branch(benchmark::State& state, const std::vector<cv::Mat>& images) {
  const LowLevelOptions options;
  const Executor executor(static_cast<int>(state.range(0)));
  const Executor serial(1);
  LowLevelFrame frame;
  frame.Prepare(images.front().cols, images.front().rows);
  // Mean counts per image, and the check against RunLowLevelSerial (also a warm-up).
  double arcs = 0, ellipses = 0, lines = 0;
  for (const cv::Mat& m : images) {
    RunLowLevelSerial(bench::GreyView(m), options, frame);
    arcs += frame.arcs().Size();
    ellipses += frame.summary().ellipses.ellipses;
    lines += frame.lines().Size();
    const uint32_t expected = Found<kCurves>(frame);
    RunBefore<kCurves>(m, options, serial, frame);
    RunBranch<kCurves>(options, executor, frame);
    if (Found<kCurves>(frame) != expected) {
      state.SkipWithError("the branch differs from RunLowLevelSerial");
      return;
    }
  }
  const auto n = static_cast<double>(images.size());
  if constexpr (kCurves) {
    state.counters["arcs"] = arcs / n;
    state.counters["ellipses"] = ellipses / n;
  } else {
    state.counters["lines"] = lines / n;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    RunBefore<kCurves>(images[i], options, serial, frame);
    state.ResumeTiming();
    RunBranch<kCurves>(options, executor, frame);
    i = (i + 1) % images.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_EllipseVerdicts(benchmark::State& state, const std::vector<cv::Mat>& images) {
  constexpr uint64_t kCycles = 35000;  // about 50 ms of the loop (docs/RESULTS.md)
  GestaltOptions options;
  if (state.range(0) == 0) options.verdicts.max_interior_shading = kShadingOff;
  std::vector<LowLevelFrame> frames(images.size());
  std::vector<GestaltTree> trees(images.size());
  EllipseVerdicts verdicts;
  double measured = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    RunLowLevelSerial(bench::GreyView(images[i]), LowLevelOptions{}, frames[i]);
    trees[i].Prepare(frames[i], options);
    trees[i].Run(Budget::Cycles(kCycles));
    trees[i].JudgeEllipses(verdicts);
    for (const float s : verdicts.shading) measured += s >= 0 ? 1 : 0;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    trees[i].JudgeEllipses(verdicts);
    benchmark::DoNotOptimize(verdicts.verdict.data());
    i = (i + 1) % trees.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["measured"] = measured / static_cast<double>(images.size());
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    benchmark::RegisterBenchmark(("BM_EllipseFinder" + suffix).c_str(), BM_EllipseFinder,
                                 set.images);
    benchmark::RegisterBenchmark(("BM_CurveBranch" + suffix).c_str(), BM_Branch<true>, set.images)
        ->ArgName("threads")
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("BM_LineBranch" + suffix).c_str(), BM_Branch<false>, set.images)
        ->ArgName("threads")
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("BM_EllipseVerdicts" + suffix).c_str(), BM_EllipseVerdicts,
                                 set.images)
        ->ArgName("shading")
        ->Arg(0)
        ->Arg(1);
  });
}
}  // namespace bench
}  // namespace gestalt
