// `gestalt detect`: run the detector over image files and folders, writing one JSON result
// (shared/eval/README.md format) and optionally one overlay PNG per image.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/image_io.h"
#include "pipeline/stream.h"
#include "tools/result_writer.h"

namespace gestalt {

struct DetectOptions {
  std::vector<std::string> inputs;                   // image files or folders (not recursive)
  std::optional<std::filesystem::path> out_dir;      // DIR/<stem>.json
  std::optional<std::filesystem::path> overlay_dir;  // DIR/<stem>.png
  int threads = 0;                                   // 0: all hardware threads
  double budget_ms = 100;      // per image: grey + low-level + grouping (wall clock)
  int64_t budget_cycles = -1;  // growth cycles; >= 0 makes the run reproducible
  uint64_t seed = 1;           // growth-order seed
  OverlayLayers overlay_layers;
  bool quiet = false;  // no per-image progress lines
  ImageLimits limits;
  StreamOptions stream;
  // "NAME=VALUE" overrides of tuning options (SettingNames()), applied to `stream` in order.
  std::vector<std::string> settings;
};

// The names `--set` accepts, e.g. "rectangles.min_support": the thresholds the ablations in
// docs/RESULTS.md vary, so that every row there is one command line.
std::vector<std::string> SettingNames();

// Applies one "NAME=VALUE" to `options`; an unknown name or a bad value is an error naming it.
Status ApplySetting(const std::string& setting, StreamOptions& options);

// Runs the command; returns the process exit status: 0 if every input was processed, 1 if
// any input failed (each failure is one line on stderr naming the file and the problem).
int RunDetect(const DetectOptions& options);

}  // namespace gestalt
