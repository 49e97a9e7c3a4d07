#include "pipeline/low_level_stage.h"

namespace gestalt {

void RunLowLevel(ImageView<const uint8_t> gray, const LowLevelOptions& options,
                 const Executor& executor, LowLevelFrame& frame) {
  if (executor.threads() == 1) {
    RunLowLevelSerial(gray, options, frame);
    return;
  }
  frame.Prepare(gray.width, gray.height);
  executor.For(frame.BandCount(), [&](int b) { frame.GradientBand(gray, b); });
  executor.For(frame.BandCount(), [&](int b) { frame.SuppressBand(options, b); });
  frame.LinkEdges(options);
  executor.For(frame.ChainChunkCount(), [&](int c) { frame.SplitChainChunk(options, c); });
  frame.CollectPieces(options);
  executor.For(frame.LineChunkCount(), [&](int c) { frame.FitLineChunk(c); });
  frame.FinishLines(options);
}

}  // namespace gestalt
