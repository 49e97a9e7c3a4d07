// The low-level stage run with an Executor: the phases of engine/low_level.h, each band /
// chunk phase as a parallel loop. Output is identical to RunLowLevelSerial() at any thread
// count (fixed band and chunk sizes, order-independent sums; tested).
#pragma once

#include "engine/low_level.h"
#include "pipeline/executor.h"

namespace gestalt {

// Runs the stage for `input` into `frame`. Call inside executor.Run() when it has threads.
void RunLowLevel(const LowLevelInput& input, const LowLevelOptions& options,
                 const Executor& executor, LowLevelFrame& frame);

}  // namespace gestalt
