// Scaling frames down to the working size (StreamOptions::max_size): our AreaScaler against
// OpenCV's cv::resize with INTER_AREA, in the same run, on a 1920 x 1080 grey frame of noise.
//
//   BM_AreaScaler/<W>x<H>      pipeline AreaScaler::Scale (allocates nothing once sized)
//   BM_OpenCvAreaResize/<W>x<H> cv::resize(..., cv::INTER_AREA) into a reused cv::Mat
//
// 960 x 540 is whole 2 x 2 blocks (the default for 1080p); 1024 x 576 covers parts of pixels.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "bench/support/bench_inputs.h"
#include "pipeline/image_io.h"

namespace gestalt {
namespace {

cv::Mat Frame1080p() {
  cv::Mat image(1080, 1920, CV_8UC1);
  cv::randu(image, 0, 256);
  return image;
}

void BM_AreaScaler(benchmark::State& state) {
  const cv::Mat in = Frame1080p();
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  AreaScaler scaler;
  cv::Mat out;
  if (!scaler.Scale(in, size, out).ok()) state.SkipWithError("Scale failed");
  for (auto _ : state) {
    (void)scaler.Scale(in, size, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations() * in.total());
}

void BM_OpenCvAreaResize(benchmark::State& state) {
  const cv::Mat in = Frame1080p();
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat out;
  for (auto _ : state) {
    cv::resize(in, out, size, 0, 0, cv::INTER_AREA);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations() * in.total());
}

}  // namespace

namespace bench {
// bench_main.cc's hook; this binary needs no input images.
void RegisterAll() {
  using Fn = void (*)(benchmark::State&);
  const std::pair<const char*, Fn> runs[] = {{"BM_AreaScaler", BM_AreaScaler},
                                             {"BM_OpenCvAreaResize", BM_OpenCvAreaResize}};
  for (const auto& [name, fn] : runs) {
    benchmark::RegisterBenchmark(name, fn)
        ->Args({960, 540})
        ->Args({1024, 576})
        ->Unit(benchmark::kMillisecond);
  }
}
}  // namespace bench
}  // namespace gestalt
