// The OpenCV image boundary: reading image files with clear, file-naming errors, and turning
// any supported pixel format into the 8-bit grey image the kernels read.
//
// Supported: PNG and JPEG (decoded by libpng and libjpeg-turbo, pipeline/image_decode.h) and
// whatever else OpenCV's imgcodecs decodes (BMP, TIFF, WebP, PNM, ...), 8- or 16-bit, 1, 3 or
// 4 channels (alpha is ignored). Files are checked before decoding: the size
// in the header against ImageLimits, PNG/JPEG signatures, and a JPEG must end with its EOI
// marker (a truncated JPEG is rejected rather than decoded into grey garbage).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/status.h"
#include "kernels/image_view.h"

namespace gestalt {

struct ImageLimits {
  // Largest accepted image, in pixels: 50 MP covers 8K video frames (33 MP) and most camera
  // sensors while bounding a frame's buffers (~25 bytes per pixel) to about 1.3 GB.
  int64_t max_pixels = 50'000'000;
  // Largest side: pixel indices are 32-bit and row offsets int; 2^15 keeps far from both.
  int max_side = 32768;
};

// True for the file extensions a folder scan picks up (case-insensitive).
bool HasImageExtension(const std::filesystem::path& path);

// Reads and decodes `path` into `image` (as stored: depth and channels unchanged).
// `bytes` is reusable scratch for the file contents. Errors name the problem, not the file
// (the caller prefixes the path).
Status ReadImageFile(const std::filesystem::path& path, const ImageLimits& limits,
                     std::vector<uint8_t>& bytes, cv::Mat& image);

// Converts a decoded image to 8-bit grey (luminance, cv::COLOR_BGR2GRAY weights; 16-bit is
// scaled by 1/257). `gray` is reused when it already has the right size.
Status ToGray8(const cv::Mat& image, cv::Mat& gray);

// Two chromaticity planes of an 8-bit image of 3 or 4 channels (B, G, R, alpha dropped), each
// reused when it has the right size already: 128 + kChromaScale (R - G) / (R + G + B + k) and
// 128 + kChromaScale (R + G - 2B) / (2 (R + G + B + k)), k = kChromaDarkOffset, clamped to
// [0, 255]. Dividing by the brightness makes them blind to shading (a cylinder's blue shades
// from dark to light in B, hardly in chroma), the offset keeps the noise of dark pixels from
// being magnified. False, and the planes untouched, for any other image.
bool ChromaPlanes(const cv::Mat& image, std::array<cv::Mat, 2>& planes);
// Full scale of the chroma planes: a pure red pixel is 128 levels from grey in the first.
inline constexpr float kChromaScale = 128.0f;
// Brightness offset of the chroma planes, in summed grey levels of the three channels (a mean
// level of 32): below it, chroma fades towards grey with the brightness.
inline constexpr float kChromaDarkOffset = 96.0f;

// Scaling an 8-bit grey image down by area averaging (each output pixel is the mean of the
// input area it covers, partly covered input pixels weighted by their share, as OpenCV's
// INTER_AREA), with tables and buffers kept between calls: once sized, scaling frames of the
// same two sizes allocates nothing. Not thread-safe; one per frame slot.
class AreaScaler {
 public:
  // `size` at most the input's along both axes (and at least 1 x 1); `out` is reused when it
  // has that size already.
  Status Scale(const cv::Mat& gray, cv::Size size, cv::Mat& out);

 private:
  // Along one axis, output k averages the `taps` inputs first[k], first[k] + 1, ... with the
  // weights weight[k * taps ...], which sum to 1 (the same count for every k, padded with
  // zeros, so the loop over them has a fixed length).
  struct Axis {
    int in = 0, out = 0, taps = 0;
    std::vector<int> first;
    std::vector<float> weight;
  };
  static void Build(int in, int out, Axis& axis);
  Axis x_, y_;
  std::vector<float> row_;  // one input row scaled along x
  std::vector<float> acc_;  // the output row being summed
};

// A borrowed view of an 8-bit single-channel cv::Mat.
ImageView<const uint8_t> ViewOf(const cv::Mat& gray);

}  // namespace gestalt
