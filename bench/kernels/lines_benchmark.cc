// Throughput of the line kernels (kernels/lines.h), all chains / pieces of one image per
// iteration, in pixels/s of the image they came from (plus edgels/s or lines/s).
//
//   BM_SplitChain/<input>/<W>x<H>  SplitChain on every linked chain of the image
//   BM_FitLineTls/<input>/<W>x<H>  FitLineTls on every piece of at least min_edgels edgels
//
// The chains come from the edge kernels with default options, computed before timing.
// Inputs rotate over bench::kRotation images per set (bench/support/bench_inputs.h).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "kernels/edges.h"
#include "kernels/lines.h"

namespace gestalt {
namespace {

struct Piece {
  uint32_t first;
  uint32_t count;
};

// The chains of one image, their split marks and the pieces they give.
struct LineCase {
  int64_t pixels = 0;
  EdgelChains chains;
  std::vector<uint8_t> breaks;  // per edgel
  std::vector<Piece> pieces;
};

LineCase PrepareCase(const cv::Mat& gray) {
  const EdgeOptions edge_options;
  const LineFitOptions line_options;
  LineCase c;
  c.pixels = static_cast<int64_t>(gray.cols) * gray.rows;
  EdgeScratch scratch;
  scratch.Reserve(gray.cols, gray.rows);
  std::vector<int16_t> row_tmp(2 * static_cast<std::size_t>(gray.cols));
  ComputeGradientRows(bench::GreyView(gray), {0, gray.rows}, scratch, row_tmp);
  const MaximaStats stats = SuppressNonMaximaRows({0, gray.rows}, edge_options, scratch);
  LinkEdges(ComputeThresholds(stats, edge_options), edge_options, scratch, c.chains);
  c.breaks.assign(c.chains.x.size(), 0);
  const std::span<const float> xs(c.chains.x);
  const std::span<const float> ys(c.chains.y);
  const std::span<uint8_t> breaks(c.breaks);
  const auto min_edgels = static_cast<uint32_t>(line_options.min_edgels);
  for (std::size_t k = 0; k < c.chains.ChainCount(); ++k) {
    const auto begin = static_cast<uint32_t>(c.chains.ChainBegin(k));
    const uint32_t end = c.chains.chain_end[k];
    SplitChain(xs.subspan(begin, end - begin), ys.subspan(begin, end - begin),
               line_options.split_tolerance_px, breaks.subspan(begin, end - begin));
    // Pieces as engine/low_level.cc collects them: break to break, both ends included.
    uint32_t first = begin;
    for (uint32_t e = begin + 1; e < end; ++e) {
      if (!c.breaks[e]) continue;
      if (e - first + 1 >= min_edgels) c.pieces.push_back({first, e - first + 1});
      first = e;
    }
  }
  return c;
}

std::vector<LineCase> PrepareCases(const std::vector<cv::Mat>& images) {
  std::vector<LineCase> cases;
  for (const cv::Mat& m : images) cases.push_back(PrepareCase(m));
  return cases;
}

void BM_SplitChain(benchmark::State& state, const std::vector<cv::Mat>& images) {
  std::vector<LineCase> cases = PrepareCases(images);
  const LineFitOptions options;
  uint64_t edgels = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    LineCase& c = cases[i];
    const std::span<const float> xs(c.chains.x);
    const std::span<const float> ys(c.chains.y);
    const std::span<uint8_t> breaks(c.breaks);
    for (std::size_t k = 0; k < c.chains.ChainCount(); ++k) {
      const std::size_t begin = c.chains.ChainBegin(k);
      const std::size_t n = c.chains.chain_end[k] - begin;
      SplitChain(xs.subspan(begin, n), ys.subspan(begin, n), options.split_tolerance_px,
                 breaks.subspan(begin, n));
    }
    benchmark::DoNotOptimize(c.breaks.data());
    benchmark::ClobberMemory();
    edgels += c.chains.x.size();
    i = (i + 1) % cases.size();
  }
  state.SetItemsProcessed(state.iterations() * cases.front().pixels);
  state.counters["edgels/s"] =
      benchmark::Counter(static_cast<double>(edgels), benchmark::Counter::kIsRate);
}

void BM_FitLineTls(benchmark::State& state, const std::vector<cv::Mat>& images) {
  std::vector<LineCase> cases = PrepareCases(images);
  uint64_t lines = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const LineCase& c = cases[i];
    const std::span<const float> xs(c.chains.x);
    const std::span<const float> ys(c.chains.y);
    float sum = 0;
    for (const Piece& p : c.pieces) {
      const FittedLine f = FitLineTls(xs.subspan(p.first, p.count), ys.subspan(p.first, p.count));
      sum += f.x1 + f.y2 + f.rms;
    }
    benchmark::DoNotOptimize(sum);
    lines += c.pieces.size();
    i = (i + 1) % cases.size();
  }
  state.SetItemsProcessed(state.iterations() * cases.front().pixels);
  state.counters["lines/s"] =
      benchmark::Counter(static_cast<double>(lines), benchmark::Counter::kIsRate);
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    benchmark::RegisterBenchmark(("BM_SplitChain" + suffix).c_str(), BM_SplitChain, set.images);
    benchmark::RegisterBenchmark(("BM_FitLineTls" + suffix).c_str(), BM_FitLineTls, set.images);
  });
}
}  // namespace bench
}  // namespace gestalt
