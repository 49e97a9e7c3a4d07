#include "pipeline/stream.h"

#include <tbb/flow_graph.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <string>

#include "pipeline/executor.h"
#include "pipeline/image_io.h"
#include "pipeline/low_level_stage.h"

namespace gestalt {

cv::Size WorkingSize(cv::Size input, int max_size) {
  const int longer = std::max(input.width, input.height);
  if (max_size <= 0 || longer <= max_size) return input;
  const double f = static_cast<double>(max_size) / longer;
  return {std::max(1, static_cast<int>(std::lround(input.width * f))),
          std::max(1, static_cast<int>(std::lround(input.height * f)))};
}

namespace {
// Enough growth cycles to allocate the Gestalt stores' first blocks; the warm-up is not about
// results.
constexpr int64_t kWarmUpCycles = 2000;
}  // namespace

struct StreamProcessor::Impl {
  explicit Impl(int threads) : executor(threads) {}
  Executor executor;
};

Status StreamOptions::Validate() const {
  if (threads < 0) return InvalidArgument("threads must be >= 0");
  if (frames_in_flight < 0) return InvalidArgument("frames_in_flight must be >= 0");
  if (max_size != 0 && max_size < kMinWorkingSize) {
    return InvalidArgument("max_size must be 0 (never scale) or at least " +
                           std::to_string(kMinWorkingSize) + " pixels");
  }
  if (budget.ms < 0 && budget.cycles < 0) {
    return InvalidArgument("the budget needs milliseconds or cycles");
  }
  if (Status s = gestalts.Validate(); !s.ok()) return s;
  return low_level.Validate();
}

StreamProcessor::StreamProcessor(const StreamOptions& options)
    : options_(options), impl_(std::make_unique<Impl>(options.threads)) {
  const int t = impl_->executor.threads();
  const int slots = options.frames_in_flight > 0 ? options.frames_in_flight : t;
  pool_.resize(static_cast<std::size_t>(slots));
  // OpenCV initialises its colour-conversion dispatch on first use (about 5 ms here): pay it
  // now, not inside the first frame's budget.
  cv::Mat tiny(2, 2, CV_8UC3, cv::Scalar::all(0)), tiny_gray;
  (void)ToGray8(tiny, tiny_gray);
  WarmUp();
}

void StreamProcessor::WarmUp() {
  // Reserved even without a warm-up frame: the room does not depend on the frame size.
  for (Frame& f : pool_) {
    f.gestalts.Reserve(options_.capacity);
    f.ellipse_verdicts.Reserve(options_.capacity.grouping.ellipses, options_.capacity.cylinders);
  }
  const cv::Size size = options_.warm_up_size;
  if (size.width <= 0 || size.height <= 0) return;
  // A frame of that size with some structure (a grid of grey squares), so that every buffer
  // of the low-level stage and of the Gestalt tree is allocated and touched: the first real
  // frames of each slot then pay no first-touch page faults inside their budget.
  cv::Mat gray(size, CV_8UC1, cv::Scalar::all(60));
  constexpr int kCell = 48;
  for (int y = kCell / 2; y + kCell / 2 < size.height; y += kCell) {
    for (int x = kCell / 2; x + kCell / 2 < size.width; x += kCell) {
      gray(cv::Rect(x, y, kCell / 2, kCell / 2)).setTo(cv::Scalar::all(180));
    }
  }
  // Frames of this size are scaled down (StreamOptions::max_size): warm the scaler's tables
  // and buffers too, and the stages at the working size.
  const cv::Size working = WorkingSize(size, options_.max_size);
  // Inside the executor's arena, as RunLowLevel asks: on the stream's threads, not on every
  // hardware thread.
  impl_->executor.Run([&] {
    for (Frame& f : pool_) {
      const cv::Mat* image = &gray;
      if (working != size) {
        gray.copyTo(f.full_gray);
        if (f.scaler.Scale(f.full_gray, working, f.gray).ok()) image = &f.gray;
      }
      RunLowLevel(ViewOf(*image), options_.low_level, impl_->executor, f.low_level);
      const LowLevelFrame& ll = f.low_level;
      f.gestalts.Prepare(ll, options_.gestalts);
      f.gestalts.Run(Budget::Cycles(kWarmUpCycles));
    }
  });
}

StreamProcessor::~StreamProcessor() = default;

int StreamProcessor::threads() const { return impl_->executor.threads(); }

namespace {

std::atomic<AllocationProbe> g_probe{nullptr};

double MsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// LoadFn as a random-access source of `count` frames.
class CountedSource final : public FrameSource {
 public:
  CountedSource(std::size_t count, const LoadFn& load) : count_(count), load_(load) {}
  bool sequential() const override { return false; }
  Status Read(std::size_t index, cv::Mat& image, double&, bool& end) override {
    if (index >= count_) {
      end = true;
      return Status::Ok();
    }
    return load_(index, image);
  }

 private:
  std::size_t count_;
  const LoadFn& load_;
};

// Reads frame `index` from the source into the slot, timing it; never throws. Returns false
// when the source has no such frame: the slot's state (status, index, time) is then left as it
// was. (A random-access frame read after a lower index ended is computed but not delivered.)
bool ReadInto(FrameSource& source, std::size_t index, Frame& f) {
  const auto start = std::chrono::steady_clock::now();
  bool end = false;
  double timestamp_ms = -1;
  Status status;
  try {
    status = source.Read(index, f.image, timestamp_ms, end);
  } catch (const std::exception& e) {
    status = DataLoss(std::string("internal error while reading: ") + e.what());
  }
  if (end) return false;
  f.index = index;
  f.status = std::move(status);
  f.timestamp_ms = timestamp_ms;
  f.load_ms = MsSince(start);
  return true;
}

}  // namespace

void SetAllocationProbe(AllocationProbe probe) { g_probe.store(probe); }

void StreamProcessor::Compute(Frame& frame) {
  frame.detect_ms = frame.group_ms = frame.total_ms = 0;
  frame.allocations = -1;
  frame.ellipse_verdicts.verdict.clear();
  if (!frame.status.ok()) return;
  const AllocationProbe probe = g_probe.load(std::memory_order_relaxed);
  const int64_t allocations_before = probe ? probe() : 0;
  try {
    const auto start = std::chrono::steady_clock::now();
    frame.scale_x = frame.scale_y = 1;
    const cv::Size size = WorkingSize(frame.image.size(), options_.max_size);
    const bool scaled = size != frame.image.size();
    frame.status = ToGray8(frame.image, scaled ? frame.full_gray : frame.gray);
    if (!frame.status.ok()) return;
    if (scaled) {
      frame.status = frame.scaler.Scale(frame.full_gray, size, frame.gray);
      if (!frame.status.ok()) return;
      frame.scale_x = static_cast<double>(size.width) / frame.image.cols;
      frame.scale_y = static_cast<double>(size.height) / frame.image.rows;
    }
    frame.has_colour = options_.low_level.edges.colour &&
                       ChromaPlanes(frame.image, scaled ? frame.full_chroma : frame.chroma);
    if (frame.has_colour && scaled) {
      for (int c = 0; c < 2 && frame.status.ok(); ++c) {
        frame.status = frame.scaler.Scale(frame.full_chroma[c], size, frame.chroma[c]);
      }
      if (!frame.status.ok()) return;
    }
    const LowLevelInput input =
        frame.has_colour
            ? LowLevelInput(ViewOf(frame.gray), {ViewOf(frame.chroma[0]), ViewOf(frame.chroma[1])})
            : LowLevelInput(ViewOf(frame.gray));
    RunLowLevel(input, options_.low_level, impl_->executor, frame.low_level);
    frame.detect_ms = MsSince(start);
    const auto group_start = std::chrono::steady_clock::now();
    const LowLevelFrame& ll = frame.low_level;
    frame.gestalts.Prepare(ll, options_.gestalts);
    Budget budget = options_.budget;
    if (budget.ms >= 0) {
      // What is left of the frame's budget after the low-level stage and Prepare().
      budget.ms = std::max(0.0, budget.ms - MsSince(start));
    }
    if (options_.observer) {
      frame.gestalts.Run(budget, [&](const GestaltEvent& e) { options_.observer(frame, e); });
    } else {
      frame.gestalts.Run(budget);
    }
    frame.gestalts.JudgeEllipses(frame.ellipse_verdicts);
    frame.group_ms = MsSince(group_start);
    frame.total_ms = frame.detect_ms + frame.group_ms;
  } catch (const std::exception& e) {
    frame.status = DataLoss(std::string("internal error: ") + e.what());
    frame.ellipse_verdicts.verdict.clear();
  }
  if (probe) frame.allocations = probe() - allocations_before;
}

void StreamProcessor::Run(std::size_t count, const LoadFn& load, const SinkFn& sink) {
  CountedSource source(count, load);
  (void)Run(source, sink);
}

std::size_t StreamProcessor::Run(FrameSource& source, const SinkFn& sink) {
  const std::size_t slots = pool_.size();
  auto slot = [&](std::size_t i) -> Frame& { return pool_[i % slots]; };
  std::size_t delivered = 0;
  // Called in index order, one frame at a time.
  auto deliver = [&](Frame& f, std::chrono::steady_clock::time_point compute_start) {
    f.latency_ms = MsSince(compute_start);
    ++delivered;
    try {
      sink(f);
    } catch (...) {
      // The sink is the caller's; it must not throw, but one bad frame never stops a stream.
    }
  };
  const bool sequential = source.sequential();
  if (impl_->executor.threads() == 1) {
    for (std::size_t i = 0;; ++i) {
      Frame& f = slot(i);
      if (!ReadInto(source, i, f)) break;
      const auto start = std::chrono::steady_clock::now();
      Compute(f);
      deliver(f, start);
    }
    return delivered;
  }
  // What travels through the graph: a frame index, or an end marker for an index the source
  // does not have (at most the pool size of them, after the last frame).
  struct Ticket {
    std::size_t index = 0;
    bool end = false;
  };
  std::vector<std::chrono::steady_clock::time_point> starts(slots);
  impl_->executor.Run([&] {
    namespace flow = tbb::flow;
    flow::graph g;
    std::size_t next = 0;
    // The lowest index the source ended at so far (SIZE_MAX: none): no frame past it is read.
    std::atomic<std::size_t> first_end{SIZE_MAX};
    const auto ended = [&] { return first_end.load() != SIZE_MAX; };
    const auto note_end = [&](std::size_t index) {
      std::size_t seen = first_end.load();
      while (index < seen && !first_end.compare_exchange_weak(seen, index)) {
      }
    };
    flow::input_node<Ticket> input(g, [&](tbb::flow_control& fc) -> Ticket {
      if (ended()) {
        fc.stop();
        return {};
      }
      return {next++, false};
    });
    flow::limiter_node<Ticket> limiter(g, slots);
    // Sequential sources: one read at a time, in index order (the limiter passes tickets in
    // order and a serial node queues them first in, first out).
    flow::function_node<Ticket, Ticket> read(g, flow::serial, [&](Ticket t) {
      t.end = ended() || !ReadInto(source, t.index, slot(t.index));
      if (t.end) note_end(t.index);
      return t;
    });
    flow::function_node<Ticket, Ticket> compute(g, flow::unlimited, [&](Ticket t) {
      if (!sequential && !t.end) {
        t.end = t.index > first_end.load() || !ReadInto(source, t.index, slot(t.index));
        if (t.end) note_end(t.index);
      }
      if (!t.end) {
        starts[t.index % slots] = std::chrono::steady_clock::now();
        Compute(slot(t.index));
      }
      return t;
    });
    flow::sequencer_node<Ticket> order(g, [](const Ticket& t) { return t.index; });
    // The frames delivered are the source's first ones, without a gap: a random-access
    // source's reads run concurrently, so one that ends (a stop request landing between two
    // reads) can come after a later index was read; frames past the first end are dropped.
    bool delivered_all = false;
    flow::function_node<Ticket, flow::continue_msg> output(g, flow::serial, [&](Ticket t) {
      delivered_all = delivered_all || t.end;
      if (!delivered_all) deliver(slot(t.index), starts[t.index % slots]);
      return flow::continue_msg();
    });
    flow::make_edge(input, limiter);
    if (sequential) {
      flow::make_edge(limiter, read);
      flow::make_edge(read, compute);
    } else {
      flow::make_edge(limiter, compute);
    }
    flow::make_edge(compute, order);
    flow::make_edge(order, output);
    flow::make_edge(output, limiter.decrementer());
    input.activate();
    g.wait_for_all();
  });
  return delivered;
}

}  // namespace gestalt
