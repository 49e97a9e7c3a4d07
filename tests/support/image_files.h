// Bytes of image files for tests of the file boundary: encoded images (cv::imencode) and
// hand-made PNG headers for sizes no encoder writes (0 x 0, huge).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace gestalt::testing {

// The file contents of `image` encoded as `ext` (".png", ".jpg", ...); aborts if OpenCV cannot.
std::string EncodeImage(const std::string& ext, const cv::Mat& image);

// A PNG of only the signature and an IHDR chunk (correct CRC) for an 8-bit grey w x h image:
// what a reader sees of a 0 x 0 image, or of a huge one before it decodes anything.
std::string PngHeaderOnly(uint32_t width, uint32_t height);

}  // namespace gestalt::testing
