#include "tests/support/image_files.h"

#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace gestalt::testing {
namespace {

void AppendBigEndian32(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>(v >> shift));
}

// CRC-32 (ISO 3309, the one PNG chunks carry), bit by bit: tests need no speed.
uint32_t Crc32(const std::string& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (const char c : bytes) {
    crc ^= static_cast<uint8_t>(c);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

}  // namespace

std::string EncodeImage(const std::string& ext, const cv::Mat& image) {
  std::vector<uint8_t> buf;
  if (!cv::imencode(ext, image, buf)) {
    std::fprintf(stderr, "cv::imencode(%s) failed\n", ext.c_str());
    std::abort();
  }
  return {buf.begin(), buf.end()};
}

std::string PngHeaderOnly(uint32_t width, uint32_t height) {
  std::string chunk = "IHDR";
  AppendBigEndian32(chunk, width);
  AppendBigEndian32(chunk, height);
  chunk += std::string{'\x08', '\0', '\0', '\0', '\0'};  // 8-bit grey, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  AppendBigEndian32(png, 13);  // IHDR data length
  png += chunk;
  AppendBigEndian32(png, Crc32(chunk));
  return png;
}

}  // namespace gestalt::testing
