#include "pipeline/low_level_stage.h"

namespace gestalt {

void RunLowLevel(const LowLevelInput& input, const LowLevelOptions& options,
                 const Executor& executor, LowLevelFrame& frame) {
  if (executor.threads() == 1) {
    RunLowLevelSerial(input, options, frame);
    return;
  }
  frame.Prepare(input.gray.width, input.gray.height, input.UsesColour(options));
  executor.For(frame.BandCount(), [&](int b) { frame.GradientBand(input, options, b); });
  executor.For(frame.BandCount(), [&](int b) { frame.SuppressBand(options, b); });
  frame.LinkEdges(options);
  // Lines and curves share the chains: one loop cuts both (chunk c < chains: lines).
  const int chains = frame.ChainChunkCount();
  executor.For(2 * chains, [&](int c) {
    if (c < chains) {
      frame.SplitChainChunk(options, c);
    } else {
      frame.CutArcChunk(options, c - chains);
    }
  });
  executor.Invoke(
      [&] {
        frame.CollectPieces(options);
        executor.For(frame.LineChunkCount(), [&](int c) { frame.FitLineChunk(c); });
        frame.FinishLines(options);
      },
      [&] {
        frame.CollectArcs(options);
        executor.For(frame.ArcChunkCount(), [&](int c) { frame.FitArcChunk(c); });
      });
  frame.FindEllipses(options);
}

}  // namespace gestalt
