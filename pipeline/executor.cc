#include "pipeline/executor.h"

#include <opencv2/core.hpp>
#include <thread>

namespace gestalt {

Executor::Executor(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads_ = threads;
  // Our parallelism is explicit; OpenCV's calls (colour conversion, decoding) stay serial so
  // they don't add a second pool of threads on top of ours.
  cv::setNumThreads(1);
  if (threads_ > 1) arena_ = std::make_unique<tbb::task_arena>(threads_);
}

}  // namespace gestalt
