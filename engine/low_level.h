// The low-level stage of one frame: image -> edges -> edge segments -> lines, and beside the
// lines, edge segments -> arcs -> convex arc groups -> ellipses.
//
// LowLevelFrame holds every buffer the stage needs for one image size (reserved once by
// Prepare(); a second frame of the same size allocates nothing). The stage is cut into phases;
// the "band" and "chunk" phases touch disjoint rows / chains / lines per index and may run
// concurrently for different indices, the others are serial. Band and chunk sizes are fixed
// constants, never derived from the thread count, so the output is the same at any number of
// threads. RunLowLevelSerial() runs all phases in order on the calling thread; the pipeline
// layer runs the same phases in a oneTBB arena (pipeline/low_level_stage.h).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/arcs.h"
#include "engine/ellipses.h"
#include "engine/lines.h"
#include "engine/segments.h"
#include "engine/status.h"
#include "kernels/arcs.h"
#include "kernels/edges.h"
#include "kernels/image_view.h"
#include "kernels/lines.h"

namespace gestalt {

struct LowLevelOptions {
  EdgeOptions edges;
  LineFitOptions lines;
  ArcFitOptions arcs;
  EllipseOptions ellipses;
  // Turns arcs and ellipses off (a line-only run, e.g. the line-detector comparison).
  bool curves = true;
  Status Validate() const;
};

// What the stage reads: the grey image and, optionally, two chroma planes of the same size
// (pipeline/image_io.h ChromaPlanes). With chroma and EdgeOptions::colour, edges come from the
// colour gradient (kernels/edges.h ComputeColourGradientRows); the grey levels the Gestalt tree
// reads beside lines stay grey. A grey view converts implicitly: a grey-only input.
struct LowLevelInput {
  LowLevelInput(ImageView<const uint8_t> g) : gray(g) {}  // NOLINT(google-explicit-constructor)
  LowLevelInput(ImageView<const uint8_t> g, const std::array<ImageView<const uint8_t>, 2>& c)
      : gray(g), chroma(c) {}
  bool has_colour() const { return chroma[0].data != nullptr; }
  // Whether the stage takes its edges from the colour gradient.
  bool UsesColour(const LowLevelOptions& options) const {
    return options.edges.colour && has_colour();
  }

  ImageView<const uint8_t> gray;
  std::array<ImageView<const uint8_t>, 2> chroma{};
};

struct LowLevelSummary {
  int width = 0;
  int height = 0;
  HysteresisThresholds thresholds;  // magnitude units (kGradientScale per grey level)
  uint32_t maxima = 0;              // suppressed maxima before hysteresis
  uint32_t edgels = 0;              // edgels in segments
  uint32_t segments = 0;
  uint32_t lines = 0;
  uint32_t arcs = 0;
  // Median RMS distance (px) of the edgels of lines with >= kNoiseLineEdgels edgels from
  // their lines: the frame's edgel noise, which scales the ellipses' fit test.
  float edgel_noise_px = 0;
  EllipseSummary ellipses;
  // Reference 2.1: p_e = edgels / image area; p_ee = 1 - 1 / mean segment length (the chance
  // that the next pixel along a curve is again an edgel). Used by significance formulas.
  double p_e = 0;
  double p_ee = 0;
};

// Rows per band and chains / lines per chunk: the units of intra-frame parallel work.
inline constexpr int kBandRows = 32;
inline constexpr int kChainsPerChunk = 128;
inline constexpr int kLinesPerChunk = 256;
inline constexpr int kArcsPerChunk = 256;
// Lines this long (edgels) are long enough for their fit residual to measure noise, not the
// corners and bends the splitter leaves within its tolerance at the ends of short pieces.
inline constexpr uint32_t kNoiseLineEdgels = 20;

class LowLevelFrame {
 public:
  // Sizes every buffer for width x height; reallocates only when the image grows. `colour`:
  // this frame's edges come from the colour gradient (LowLevelInput, EdgeOptions::colour).
  void Prepare(int width, int height, bool colour = false);

  // Phases, in order. Bands: [0, BandCount()); chain chunks: [0, ChainChunkCount()), valid
  // after LinkEdges(); line chunks: [0, LineChunkCount()), valid after CollectPieces().
  int BandCount() const;
  void GradientBand(const LowLevelInput& input, const LowLevelOptions& options, int band);
  void SuppressBand(const LowLevelOptions& options, int band);
  void LinkEdges(const LowLevelOptions& options);
  int ChainChunkCount() const;
  void SplitChainChunk(const LowLevelOptions& options, int chunk);
  void CollectPieces(const LowLevelOptions& options);
  int LineChunkCount() const;
  void FitLineChunk(int chunk);
  void FinishLines(const LowLevelOptions& options);
  // The curve branch, independent of the line phases after LinkEdges() (the two may run
  // concurrently) up to FindEllipses(), which reads the edgel noise of FinishLines(): arc
  // chunks are chain chunks; fit chunks: [0, ArcChunkCount()), valid after CollectArcs().
  void CutArcChunk(const LowLevelOptions& options, int chunk);
  void CollectArcs(const LowLevelOptions& options);
  int ArcChunkCount() const;
  void FitArcChunk(int chunk);
  void FindEllipses(const LowLevelOptions& options);

  const EdgeSegmentStore& segments() const { return segments_; }
  const LineStore& lines() const { return lines_; }
  const ArcStore& arcs() const { return arcs_; }
  const EllipseStore& ellipses() const { return ellipses_; }
  EdgeMapView edge_map() const;
  const LowLevelSummary& summary() const { return summary_; }

 private:
  int width_ = 0;
  int height_ = 0;
  bool colour_ = false;
  EdgeScratch edge_scratch_;
  std::vector<int16_t> band_rows_;       // per band: kColourGradientTmpRows x width temporaries
  std::vector<uint8_t> gray_;            // the frame's grey image, copied band by band
  std::vector<MaximaStats> band_stats_;  // per band, pooled in band order
  EdgeSegmentStore segments_;
  std::vector<uint8_t> breaks_;  // per edgel: split marks (kernels/lines.h)
  std::vector<uint8_t> keep_;    // per line candidate
  LineStore lines_;
  std::vector<float> line_rms_;  // per line candidate; -1 when too short for the noise
  std::vector<float> noise_scratch_;
  std::vector<uint8_t> arc_marks_;  // per edgel: kArcFirst / kArcLast (kernels/arcs.h)
  ArcStore arcs_;
  EllipseFinder ellipse_finder_;
  EllipseStore ellipses_;
  LowLevelSummary summary_;
};

// All phases on the calling thread.
void RunLowLevelSerial(const LowLevelInput& input, const LowLevelOptions& options,
                       LowLevelFrame& frame);

}  // namespace gestalt
