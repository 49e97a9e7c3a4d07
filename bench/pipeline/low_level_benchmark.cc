// Throughput of the whole low-level stage (image -> edges -> segments -> lines), one frame per
// iteration, in pixels/s; a LowLevelFrame is reused, as in a stream of frames. The "lines"
// counter is the mean number of lines per image of the input set.
//
//   BM_LowLevel_Serial/<input>/<W>x<H>              engine RunLowLevelSerial
//   BM_LowLevel_Threads/<input>/<W>x<H>/threads:N   pipeline RunLowLevel inside Executor::Run,
//                                                   N = 1, 2 (wall-clock time)
//
// Inputs rotate over bench::kRotation images per set (bench/support/bench_inputs.h).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "engine/low_level.h"
#include "pipeline/executor.h"
#include "pipeline/low_level_stage.h"

namespace gestalt {
namespace {

int64_t Pixels(const cv::Mat& m) { return static_cast<int64_t>(m.cols) * m.rows; }

// Mean lines per image over the rotation (also a warm-up run of every image, untimed).
double MeanLines(const std::vector<cv::Mat>& images, const LowLevelOptions& options,
                 LowLevelFrame& frame) {
  double lines = 0;
  for (const cv::Mat& m : images) {
    RunLowLevelSerial(bench::GreyView(m), options, frame);
    lines += frame.lines().Size();
  }
  return lines / static_cast<double>(images.size());
}

void BM_LowLevel_Serial(benchmark::State& state, const std::vector<cv::Mat>& images) {
  const LowLevelOptions options;
  LowLevelFrame frame;
  frame.Prepare(images.front().cols, images.front().rows);
  state.counters["lines"] = MeanLines(images, options, frame);
  std::size_t i = 0;
  for (auto _ : state) {
    RunLowLevelSerial(bench::GreyView(images[i]), options, frame);
    i = (i + 1) % images.size();
  }
  state.SetItemsProcessed(state.iterations() * Pixels(images.front()));
}

void BM_LowLevel_Threads(benchmark::State& state, const std::vector<cv::Mat>& images) {
  const LowLevelOptions options;
  const Executor executor(static_cast<int>(state.range(0)));
  LowLevelFrame frame;
  frame.Prepare(images.front().cols, images.front().rows);
  state.counters["lines"] = MeanLines(images, options, frame);
  std::size_t i = 0;
  for (auto _ : state) {
    const ImageView<const uint8_t> gray = bench::GreyView(images[i]);
    executor.Run([&] { RunLowLevel(gray, options, executor, frame); });
    i = (i + 1) % images.size();
  }
  state.SetItemsProcessed(state.iterations() * Pixels(images.front()));
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    benchmark::RegisterBenchmark(("BM_LowLevel_Serial" + suffix).c_str(), BM_LowLevel_Serial,
                                 set.images);
    benchmark::RegisterBenchmark(("BM_LowLevel_Threads" + suffix).c_str(), BM_LowLevel_Threads,
                                 set.images)
        ->ArgName("threads")
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime();
  });
}
}  // namespace bench
}  // namespace gestalt
