// Helpers shared by the peer runners (peer_lines, peer_ellipses): input expansion, the median
// of timed runs, and the timing of one detection call.
#pragma once

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "pipeline/image_io.h"

namespace gestalt::peer {

// Files and folders (their image files, sorted by name) in command-line order.
inline std::vector<std::filesystem::path> ExpandInputs(const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::vector<fs::path> paths;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (!fs::is_directory(in, ec)) {
      paths.emplace_back(in);
      continue;
    }
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(in, ec)) {
      if (entry.is_regular_file(ec) && HasImageExtension(entry.path())) {
        files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    paths.insert(paths.end(), files.begin(), files.end());
  }
  return paths;
}

inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Milliseconds of one detector.Detect(gray) call.
template <typename Detector, typename Image>
double TimeDetect(Detector& detector, const Image& gray) {
  const auto start = std::chrono::steady_clock::now();
  detector.Detect(gray);
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::milli>(stop - start).count();
}

}  // namespace gestalt::peer
