// Executor: how many threads a frame's parallel phases may use.
//
// threads == 1 is a true serial path: plain loops on the calling thread, no oneTBB involved.
// threads > 1 runs loops inside a private oneTBB task_arena of that concurrency, so gestalt
// never oversubscribes the machine or competes with a host application's own arena.
// OpenCV's own thread pool is capped to 1 inside our work (see SetOpenCvThreads in the .cc).
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <memory>

namespace gestalt {

class Executor {
 public:
  // threads <= 0 means "all hardware threads".
  explicit Executor(int threads);

  int threads() const { return threads_; }

  // Runs body(i) for i in [0, n), each index exactly once; returns when all are done.
  // Must be called from inside Run() when threads() > 1 (or it uses the caller's arena).
  template <typename Body>
  void For(int n, const Body& body) const {
    if (threads_ == 1 || n <= 1) {
      for (int i = 0; i < n; ++i) body(i);
      return;
    }
    // Isolated: while this thread waits for the loop's chunks it only takes chunks of this
    // loop, never another frame's task (a whole Gestalt stage) that would delay this frame
    // past its budget.
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i != r.end(); ++i) body(i);
      });
    });
  }

  // Runs f() and g(), concurrently when threads() > 1 (isolated as For is); returns when both
  // are done.
  template <typename F, typename G>
  void Invoke(const F& f, const G& g) const {
    if (threads_ == 1) {
      f();
      g();
      return;
    }
    tbb::this_task_arena::isolate([&] { tbb::parallel_invoke(f, g); });
  }

  // Runs f inside the executor's arena (directly when serial).
  template <typename F>
  void Run(const F& f) const {
    if (threads_ == 1) {
      f();
    } else {
      arena_->execute(f);
    }
  }

 private:
  int threads_;
  std::unique_ptr<tbb::task_arena> arena_;
};

}  // namespace gestalt
