// Throughput of the edge kernels (kernels/edges.h), one whole image per iteration, in pixels/s.
//
//   BM_Gradient/<input>/<W>x<H>          ComputeGradientRows over all rows
//   BM_NonMaxSuppression/<input>/<W>x<H> SuppressNonMaximaRows over all rows (gradient ready)
//   BM_LinkEdges/<input>/<W>x<H>         hysteresis and linking (suppressed maxima ready; the
//                                        per-pixel states it consumes are restored untimed;
//                                        "edgels" is the mean it emits per image)
//
// Inputs rotate over bench::kRotation images per set (bench/support/bench_inputs.h).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "kernels/edges.h"

namespace gestalt {
namespace {

// One image with the kernel state up to (and including) suppression.
struct EdgeCase {
  cv::Mat gray;
  EdgeScratch scratch;
  std::vector<int16_t> row_tmp;
  MaximaStats stats;
  HysteresisThresholds thresholds;
  std::vector<uint8_t> suppressed_state;  // scratch.state right after suppression
  std::size_t edgels = 0;                 // edgels that linking emits
};

std::vector<EdgeCase> PrepareCases(const std::vector<cv::Mat>& images, bool suppress) {
  const EdgeOptions options;
  std::vector<EdgeCase> cases(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    EdgeCase& c = cases[i];
    c.gray = images[i];
    c.scratch.Reserve(c.gray.cols, c.gray.rows);
    c.row_tmp.resize(2 * static_cast<std::size_t>(c.gray.cols));
    ComputeGradientRows(bench::GreyView(c.gray), {0, c.gray.rows}, c.scratch, c.row_tmp);
    if (!suppress) continue;
    c.stats = SuppressNonMaximaRows({0, c.gray.rows}, options, c.scratch);
    c.thresholds = ComputeThresholds(c.stats, options);
    c.suppressed_state = c.scratch.state;
    EdgelChains chains;
    LinkEdges(c.thresholds, options, c.scratch, chains);
    c.edgels = chains.x.size();
    c.scratch.state = c.suppressed_state;
  }
  return cases;
}

int64_t Pixels(const cv::Mat& m) { return static_cast<int64_t>(m.cols) * m.rows; }

void BM_Gradient(benchmark::State& state, const std::vector<cv::Mat>& images) {
  const int w = images.front().cols;
  const int h = images.front().rows;
  EdgeScratch scratch;
  scratch.Reserve(w, h);
  std::vector<int16_t> row_tmp(2 * static_cast<std::size_t>(w));
  std::size_t i = 0;
  for (auto _ : state) {
    ComputeGradientRows(bench::GreyView(images[i]), {0, h}, scratch, row_tmp);
    benchmark::DoNotOptimize(scratch.mag.data());
    benchmark::ClobberMemory();
    i = (i + 1) % images.size();
  }
  state.SetItemsProcessed(state.iterations() * Pixels(images.front()));
}

void BM_NonMaxSuppression(benchmark::State& state, const std::vector<cv::Mat>& images) {
  std::vector<EdgeCase> cases = PrepareCases(images, /*suppress=*/false);
  const EdgeOptions options;
  std::size_t i = 0;
  for (auto _ : state) {
    EdgeCase& c = cases[i];
    MaximaStats stats = SuppressNonMaximaRows({0, c.gray.rows}, options, c.scratch);
    benchmark::DoNotOptimize(stats);
    benchmark::ClobberMemory();
    i = (i + 1) % cases.size();
  }
  state.SetItemsProcessed(state.iterations() * Pixels(images.front()));
}

void BM_LinkEdges(benchmark::State& state, const std::vector<cv::Mat>& images) {
  std::vector<EdgeCase> cases = PrepareCases(images, /*suppress=*/true);
  const EdgeOptions options;
  const std::size_t pixels = static_cast<std::size_t>(Pixels(images.front()));
  EdgelChains chains;
  chains.Reserve(pixels, pixels / 3 + 1);
  double edgels = 0;
  for (const EdgeCase& c : cases) edgels += static_cast<double>(c.edgels);
  state.counters["edgels"] = edgels / static_cast<double>(cases.size());
  std::size_t i = 0;
  for (auto _ : state) {
    EdgeCase& c = cases[i];
    // Linking marks the states it visits; give it the suppressed ones again.
    state.PauseTiming();
    c.scratch.state = c.suppressed_state;
    state.ResumeTiming();
    LinkEdges(c.thresholds, options, c.scratch, chains);
    benchmark::DoNotOptimize(chains.x.data());
    benchmark::ClobberMemory();
    i = (i + 1) % cases.size();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pixels));
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    benchmark::RegisterBenchmark(("BM_Gradient" + suffix).c_str(), BM_Gradient, set.images);
    benchmark::RegisterBenchmark(("BM_NonMaxSuppression" + suffix).c_str(), BM_NonMaxSuppression,
                                 set.images);
    benchmark::RegisterBenchmark(("BM_LinkEdges" + suffix).c_str(), BM_LinkEdges, set.images);
  });
}
}  // namespace bench
}  // namespace gestalt
