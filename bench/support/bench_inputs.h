// Benchmark inputs: 8-bit grey images of a requested size, the same on every run.
//
// Two kinds. "synthetic": scenes drawn with OpenCV from fixed cv::RNG seeds (ramps, filled
// rectangles and polygons, circles and ellipses, thin bars, seeded Gaussian noise), so every
// machine benchmarks the same pixels. "photo": real photographs, resized to the size
// (INTER_AREA when shrinking, INTER_LINEAR when enlarging), read from $GESTALT_BENCH_IMAGE (an
// image file or a folder of them) or else from <source>/../shared/data/york_urban/images; none
// when neither exists, and the photo benchmarks are then not registered. A benchmark cycles
// through kRotation images so that one image's branch pattern is not learnt.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "kernels/image_view.h"

namespace gestalt::bench {

// Images a benchmark cycles through.
inline constexpr int kRotation = 4;

struct ImageSize {
  int width;
  int height;
};
// VGA (the York Urban and synthetic data) and 4x its area.
inline constexpr std::array<ImageSize, 2> kSizes = {{{640, 480}, {1280, 960}}};

// One input set: a name for the benchmark ("synthetic", "photo") and its images, all of one
// size, CV_8UC1.
struct InputSet {
  std::string name;
  std::vector<cv::Mat> images;
};

// `count` synthetic scenes of width x height (seeds kSyntheticSeed + i).
inline constexpr uint64_t kSyntheticSeed = 20240611;
std::vector<cv::Mat> SyntheticScenes(int width, int height, int count);

// The photographs available (sorted by name); empty when there are none.
std::vector<std::filesystem::path> PhotoPaths();

// Up to `count` photographs spread evenly over PhotoPaths(), grey and resized; empty when none.
std::vector<cv::Mat> Photos(int width, int height, int count);

// "synthetic" always, "photo" when photographs exist; kRotation images each.
std::vector<InputSet> InputSets(int width, int height);

// "640x480".
std::string SizeName(ImageSize size);

// Calls f(suffix, set) for every size of kSizes and every input set of that size, with
// suffix = "/<set name>/<W>x<H>", the tail of the benchmark names.
template <typename F>
void ForEachInputSet(F&& f) {
  for (const ImageSize size : kSizes) {
    for (const InputSet& set : InputSets(size.width, size.height)) {
      f("/" + set.name + "/" + SizeName(size), set);
    }
  }
}

// Registers the benchmarks of the binary being built (each benchmark source defines it;
// bench/support/bench_main.cc calls it).
void RegisterAll();

// A borrowed view of a CV_8UC1 image.
ImageView<const uint8_t> GreyView(const cv::Mat& gray);

}  // namespace gestalt::bench
