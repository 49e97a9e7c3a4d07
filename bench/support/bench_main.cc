// The one main() of every benchmark binary: the binary's own RegisterAll() adds its
// benchmarks (they depend on the inputs found at run time), then Google Benchmark runs them.
#include <benchmark/benchmark.h>

#include "bench/support/bench_inputs.h"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  gestalt::bench::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
