// What the curved formers that run once per frame before growth cost (engine/cylinders.h,
// ways 3-5: drums from their silhouette ellipse, from two rim arcs, from one near rim):
//
//   BM_BeforeGrowth/<input>/<W>x<H>/ways:N   GestaltTree::Run for one cycle after Prepare,
//                                            in frames/s; N = 3: way 3 only, 4: ways 3 and 4,
//                                            5: ways 3-5 (the default)
//
// One cycle of growth and the end-of-run claims are timed too, the same for every N, so the
// difference between two rows of one run is what ways 4 and 5 cost. The low-level stage runs
// untimed before the timing, GestaltTree::Prepare untimed before every iteration. Counters:
// "cylinders", the mean number of hypotheses the ways made per frame. Set GESTALT_BENCH_IMAGE
// to a folder (for example ../shared/data/synth/clutter) to time other images
// (bench/support/bench_inputs.h).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <string>
#include <vector>

#include "bench/support/bench_inputs.h"
#include "engine/gestalt_tree.h"
#include "engine/low_level.h"

namespace gestalt {
namespace {

void BM_BeforeGrowth(benchmark::State& state, const std::vector<cv::Mat>& images) {
  std::vector<LowLevelFrame> frames(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    RunLowLevelSerial(bench::GreyView(images[i]), LowLevelOptions{}, frames[i]);
  }
  GestaltOptions options;
  options.cylinders.rims = state.range(0) >= 4;
  options.cylinders.near_rims = state.range(0) >= 5;
  GestaltTree tree;
  tree.Reserve(GestaltCapacity{});
  std::size_t i = 0;
  double cylinders = 0;
  for (auto _ : state) {
    state.PauseTiming();
    tree.Prepare(frames[i], options);
    state.ResumeTiming();
    tree.Run(Budget::Cycles(1));
    cylinders += tree.cylinders().Size();
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["cylinders"] = cylinders / static_cast<double>(state.iterations());
}

}  // namespace

namespace bench {

// Called by bench/support/bench_main.cc before the benchmarks run.
void RegisterAll() {
  ForEachInputSet([](const std::string& suffix, const InputSet& set) {
    benchmark::RegisterBenchmark(("BM_BeforeGrowth" + suffix).c_str(), BM_BeforeGrowth, set.images)
        ->ArgName("ways")
        ->Arg(3)
        ->Arg(4)
        ->Arg(5);
  });
}
}  // namespace bench
}  // namespace gestalt
