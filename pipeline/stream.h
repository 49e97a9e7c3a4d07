// StreamProcessor: runs the per-frame stages over a sequence of frames as a oneTBB flow graph.
//
//   input (indices, in order) -> limiter (frames in flight <= pool size)
//     -> [read: serial, in index order -- only for sequential sources (video, camera)]
//     -> frame (unlimited: frames overlap; per frame: load (random-access sources), grey,
//        low-level stage with its phases in parallel, then the anytime Gestalt stage,
//        single-threaded, until the frame's budget is spent)
//     -> sequencer (restores index order) -> sink (serial, in order) -> frees the slot
//
// So while one core runs frame N's Gestalt stage, the other runs frame N+1's edges and
// fitting -- and then its Gestalt stage, since every frame's tree is its own: the anytime
// semantics inside a frame stay exact (one thread, one cycle at a time), and frames only
// share the cores. Each frame's phases run in an isolated region (Executor::For), so a core
// waiting for its own phase never picks up another frame's long Gestalt stage.
//
// Frames live in a pool of preallocated slots; a slot's buffers are reused from frame to frame,
// which bounds memory and latency. Because frames leave the sink in order and enter the graph
// in order, the frames in flight are always consecutive indices, so slot = index % pool size.
// With threads == 1 the same stages run as a plain loop on the calling thread (no oneTBB).
// Bodies never throw: a frame that fails to load carries its Status to the sink.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/gestalt_tree.h"
#include "engine/low_level.h"
#include "engine/status.h"
#include "pipeline/image_io.h"

namespace gestalt {

struct Frame;

// `gestalt detect`'s working size (StreamOptions::max_size). Decision: the reference's pixel
// thresholds (line and arc lengths, gaps, junction radii) were set for 640 x 480 cameras. On
// the HOPE photos (1920 x 1080) the boxes and cans found at 100 ms rise from 2 and 11 at full
// size to 14 and 57 at 960, with F1 on a plateau from 800 to 1280 and lower at 640 and 1600
// (docs/RESULTS.md, "Working size"); 960 halves 1080p frames exactly (2 x 2 pixel blocks).
inline constexpr int kDefaultMaxSize = 960;

// The smallest StreamOptions::max_size: below it a frame holds too few pixels for the 5 x 5
// gradient and the 10 px minimum line to find much.
inline constexpr int kMinWorkingSize = 64;

// The size frames of `input` size are detected at: scaled down so that the longer side is
// max_size (rounded; StreamOptions::max_size), or `input` itself when it fits or max_size is 0.
cv::Size WorkingSize(cv::Size input, int max_size);

struct StreamOptions {
  int threads = 0;  // 0: all hardware threads; 1: serial
  // Pool size = frames in flight at most; 0: one per thread. More slots than threads raise
  // throughput a little when frames end early (a queued frame is ready when a core frees), but
  // oneTBB may then start a later frame before an earlier one, and the later one waits for
  // its turn at the sink: measured on playground at 20 ms, 3 slots on 2 threads gave 7 % more
  // frames/s and a p99 latency of 36 ms, 2 slots 20.5 ms (docs/RESULTS.md, "Streams").
  int frames_in_flight = 0;
  LowLevelOptions low_level;
  GestaltOptions gestalts;  // the grouping, closures ... cubes
  // Room every pool slot's Gestalt tree reserves before the warm-up, so that frames with
  // more lines or hypotheses than any before them still allocate nothing (defaults: 640 x 480
  // frames, engine/gestalt_tree.h).
  GestaltCapacity capacity;
  // Per frame. Milliseconds cover the whole frame's compute (grey conversion, low-level stage
  // and grouping; not decoding or waiting in the pipeline): grouping gets what the low-level
  // stage left. Cycles bound the grouping alone (reproducible runs). Both may be set.
  Budget budget = Budget::Milliseconds(100);
  // Frames whose longer side exceeds this many pixels are detected on a copy scaled down to
  // it (area averaging, inside the frame's budget). The Frame's Gestalts are then in the
  // copy's pixels: Frame::scale_x / scale_y (working pixels per input pixel) map them back,
  // (x + 0.5) / scale_x - 0.5. 0 (the library's default): never scale. `gestalt detect` and
  // `gestalt bench` use kDefaultMaxSize and write results in the input's pixels.
  int max_size = 0;
  // Before the first frame, every pool slot processes one synthetic frame of this size, so
  // that buffers are allocated and paged in outside any frame's budget (first-touch costs
  // about 20 ms at 640 x 480 here). Frames of another size still resize inside their
  // budget; {0, 0} turns the warm-up off.
  cv::Size warm_up_size{640, 480};
  // Sees every new hypothesis of every frame as it appears (GestaltTree::Run), on the frame's
  // thread: with frames overlapping it is called concurrently for different frames, never
  // for one frame from two threads.
  std::function<void(const Frame& frame, const GestaltEvent& event)> observer;
  Status Validate() const;
};

// One slot of the frame pool.
struct Frame {
  std::size_t index = 0;
  Status status;
  cv::Mat image;      // as loaded (kept for overlays)
  cv::Mat gray;       // 8-bit grey, what the kernels read (scaled to StreamOptions::max_size)
  cv::Mat full_gray;  // the grey image at the input's size, when `gray` is scaled down
  AreaScaler scaler;  // full_gray -> gray, its tables kept between frames
  // The chroma planes (ChromaPlanes) at the working size, and at the input's size when
  // scaled; used when EdgeOptions::colour is on and the image has colour (then has_colour).
  std::array<cv::Mat, 2> chroma;
  std::array<cv::Mat, 2> full_chroma;
  bool has_colour = false;
  // Working pixels per input pixel along x and y (1: not scaled; StreamOptions::max_size).
  double scale_x = 1, scale_y = 1;
  LowLevelFrame low_level;
  GestaltTree gestalts;
  // The ellipses' verdicts once the loop has ended (GestaltTree::JudgeEllipses): which of
  // them the frame reports (DetectedEllipses in pipeline/detector.h, gestalts.ellipses).
  // Judged inside group_ms, after the budget's loop.
  EllipseVerdicts ellipse_verdicts;
  double timestamp_ms = -1;  // the source's time of the frame (video position); -1: none
  // Wall-clock milliseconds per stage. The frame's budget covers detect_ms + group_ms.
  double load_ms = 0;     // reading and decoding (not in the budget)
  double detect_ms = 0;   // grey conversion + low-level stage
  double group_ms = 0;    // Gestalt stage (Prepare + anytime loop + ellipse verdicts)
  double total_ms = 0;    // detect_ms + group_ms: what the budget bounds
  double latency_ms = 0;  // from the start of detect to the sink (includes waiting for order)
  // operator-new calls counted by the installed AllocationProbe during detect + group (-1 with
  // no probe). The probe counts the whole process, so with frames overlapping this is an upper
  // bound for the frame (the other frames' allocations in the same window are included).
  int64_t allocations = -1;
};

// Fills `image` for frame `index`; runs concurrently for different indices.
using LoadFn = std::function<Status(std::size_t index, cv::Mat& image)>;

// Where frames come from. Random-access sources (image files) are read inside the frame's
// task, concurrently; sequential ones (a video, a camera) are read in index order, one call
// at a time, by a serial node.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual bool sequential() const = 0;
  // Reads frame `index` into `image` (and its time into `timestamp_ms`, or leaves -1). A
  // non-ok Status is that frame's error and the stream goes on; setting `end` says there is
  // no frame `index` and the stream is over (the Status is then ignored).
  virtual Status Read(std::size_t index, cv::Mat& image, double& timestamp_ms, bool& end) = 0;
};

// A process-wide count of heap allocations (operator new calls) so far, or nullptr. The
// `gestalt` program installs one (tools/allocation_probe.cc); libraries never count.
using AllocationProbe = int64_t (*)();
void SetAllocationProbe(AllocationProbe probe);
// Receives every frame once, in index order, on one thread at a time.
using SinkFn = std::function<void(const Frame& frame)>;

class StreamProcessor {
 public:
  explicit StreamProcessor(const StreamOptions& options);
  ~StreamProcessor();

  // Processes frames [0, count). Returns when every frame has reached the sink.
  void Run(std::size_t count, const LoadFn& load, const SinkFn& sink);
  // Processes the source's frames until it ends. Returns the number of frames delivered.
  std::size_t Run(FrameSource& source, const SinkFn& sink);

  int threads() const;
  // The budget of the frames started from now on.
  void set_budget(const Budget& budget) { options_.budget = budget; }
  int pool_size() const { return static_cast<int>(pool_.size()); }

 private:
  void WarmUp();
  void Compute(Frame& frame);
  StreamOptions options_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Frame> pool_;
};

}  // namespace gestalt
