// `gestalt detect`: run the detector over image files and folders, a video file or a camera,
// writing one JSON result per frame (shared/eval/README.md format) -- one file per image, or
// JSON Lines for a stream -- and optionally overlays (PNGs, or one overlay video).
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/image_io.h"
#include "pipeline/stream.h"
#include "pipeline/video_source.h"
#include "tools/result_writer.h"

namespace gestalt {

// Exit statuses of `gestalt detect` (and `gestalt bench`), as documented in README.md.
enum ExitStatus : int {
  kExitOk = 0,                // every frame processed
  kExitFrameErrors = 1,       // some inputs or frames failed (each named on stderr)
  kExitUsage = 2,             // bad command line or option value
  kExitInputUnavailable = 3,  // a video or camera could not be opened: nothing processed
  kExitStreamBroken = 4,      // a stream broke off mid-way; the frames before are written
  kExitInterrupted = 130,     // stopped by SIGINT; the frames already read are written
  kExitTerminated = 143,      // stopped by SIGTERM; the same
};

// The stream options the command line starts from: the library's, with frames scaled to
// kDefaultMaxSize (results are written in the input's pixels).
inline StreamOptions CommandLineStream() {
  StreamOptions o;
  o.max_size = kDefaultMaxSize;
  return o;
}

struct DetectOptions {
  std::vector<std::string> inputs;  // image files or folders (not recursive), or one video
  std::optional<int> camera;        // --camera N instead of inputs
  // "" none; "-": JSON Lines on stdout; "*.jsonl": JSON Lines file; otherwise a folder
  // (images: DIR/<stem>.json; a stream: DIR/<stem>.jsonl).
  std::string out;
  // "" none; a video file name (.mp4, .avi, ...): one overlay video; otherwise a folder of
  // PNGs (images: DIR/<stem>.png; a stream: DIR/<stem>_<frame>.png).
  std::string overlay;
  int threads = 0;             // 0: all hardware threads
  int frames_in_flight = 0;    // 0: StreamOptions' default (one per thread)
  std::size_t max_frames = 0;  // stop after this many frames (0: all)
  bool verbose = false;        // one line per frame on stderr
  // Clock-dependent fields (elapsed_ms, grouping_ms, timestamps of cameras) written as 0, so
  // that two runs with a cycle budget give byte-identical output.
  bool reproducible = false;
  double budget_ms = 100;      // per image: grey + low-level + grouping (wall clock)
  int64_t budget_cycles = -1;  // growth cycles; >= 0 makes the run reproducible
  uint64_t seed = 1;           // growth-order seed
  OverlayLayers overlay_layers;
  bool quiet = false;  // nothing on stderr but errors
  ImageLimits limits;
  StreamOptions stream = CommandLineStream();
  // "NAME=VALUE" overrides of tuning options (SettingNames()), applied to `stream` in order.
  std::vector<std::string> settings;
};

// One input image: a file, or an input that is unusable before loading (`error` says why).
struct Job {
  std::filesystem::path path;
  std::string error;
};

// Expands files and folders into jobs, in command-line order (folders sorted by name, not
// recursive); two inputs with one stem get an error (their results would overwrite each
// other).
std::vector<Job> ExpandInputs(const std::vector<std::string>& inputs);

// Image files as a random-access frame source: frame i is jobs[i] (at most `max_frames`, 0:
// all); the stream ends early once *stop is true.
class ImageListSource final : public FrameSource {
 public:
  ImageListSource(const std::vector<Job>& jobs, const ImageLimits& limits,
                  std::size_t max_frames = 0, const std::atomic<bool>* stop = nullptr);
  bool sequential() const override { return false; }
  Status Read(std::size_t i, cv::Mat& image, double& timestamp_ms, bool& end) override;
  std::size_t count() const { return count_; }

 private:
  const std::vector<Job>& jobs_;
  const ImageLimits& limits_;
  std::size_t count_;
  const std::atomic<bool>* stop_;
  std::size_t max_bytes_ = 0;  // largest file among the frames
};

// The size to warm a stream's frame slots up at, so that its first frames keep their budget:
// the video's announced frame size, or the first image's; `fallback` when neither is known.
cv::Size WarmUpSize(const VideoSource* video, const std::vector<Job>& jobs,
                    const ImageLimits& limits, cv::Size fallback);

// The names `--set` accepts, e.g. "rectangles.min_support": the thresholds the ablations in
// docs/RESULTS.md vary, so that every row there is one command line.
std::vector<std::string> SettingNames();

// Applies one "NAME=VALUE" to `options`; an unknown name or a bad value is an error naming it.
Status ApplySetting(const std::string& setting, StreamOptions& options);

// Runs the command; returns an ExitStatus. Each failure is one line on stderr naming the
// input and the problem; a failed frame of a stream is also a {"frame", "error"} line.
int RunDetect(const DetectOptions& options);

// The stream options a detect or bench command line asks for (settings applied, budget,
// seed, threads); a bad setting or value is an error naming it.
Status MakeStreamOptions(const DetectOptions& options, StreamOptions& stream);

}  // namespace gestalt
