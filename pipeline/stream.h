// StreamProcessor: runs the per-frame stages over a sequence of frames as a oneTBB flow graph.
//
//   input (indices, in order) -> limiter (frames in flight <= pool size)
//     -> load + low-level (unlimited: frames in parallel, each frame's phases in parallel too)
//     -> sequencer (restores index order)
//     -> grouping + sink (serial, in order: the anytime Gestalt stage) -> frees the slot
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

namespace gestalt {

struct StreamOptions {
  int threads = 0;           // 0: all hardware threads; 1: serial
  int frames_in_flight = 0;  // pool size; 0: threads + 1 (one frame per thread plus the sink's)
  LowLevelOptions low_level;
  GestaltOptions gestalts;  // the grouping, closures ... cubes
  // Per frame. Milliseconds cover the whole frame's compute (grey conversion, low-level stage
  // and grouping; not decoding or waiting in the pipeline): grouping gets what the low-level
  // stage left. Cycles bound the grouping alone (reproducible runs). Both may be set.
  Budget budget = Budget::Milliseconds(100);
  // Before the first frame, every pool slot processes one synthetic frame of this size, so
  // that buffers are allocated and paged in outside any frame's budget (first-touch costs
  // about 20 ms at 640 x 480 here). Frames of another size still resize inside their
  // budget; {0, 0} turns the warm-up off.
  cv::Size warm_up_size{640, 480};
  Status Validate() const;
};

// One slot of the frame pool.
struct Frame {
  std::size_t index = 0;
  Status status;
  cv::Mat image;  // as loaded (kept for overlays)
  cv::Mat gray;   // 8-bit grey, what the kernels read
  LowLevelFrame low_level;
  GestaltTree gestalts;
  double detect_ms = 0;  // grey conversion + low-level stage, wall clock
  double total_ms = 0;   // detect_ms + grouping, wall clock
};

// Fills `image` for frame `index`; runs concurrently for different indices.
using LoadFn = std::function<Status(std::size_t index, cv::Mat& image)>;
// Receives every frame once, in index order, on one thread at a time.
using SinkFn = std::function<void(const Frame& frame)>;

class StreamProcessor {
 public:
  explicit StreamProcessor(const StreamOptions& options);
  ~StreamProcessor();

  // Processes frames [0, count). Returns when every frame has reached the sink.
  void Run(std::size_t count, const LoadFn& load, const SinkFn& sink);

  int threads() const;
  int pool_size() const { return static_cast<int>(pool_.size()); }

 private:
  void WarmUp();
  void Process(Frame& frame, const LoadFn& load);
  void Group(Frame& frame);
  StreamOptions options_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Frame> pool_;
};

}  // namespace gestalt
