// Line kernels: splitting an ordered edgel chain into straight pieces and fitting each piece
// by total least squares. Stateless; every function reads spans and writes only its outputs.
//
// Reference: vs3-algorithms.md section 2.3 (recursive splitting with a deviation tolerance of
// 1.9 px, Rosin & West 1995). Unlike the reference, whose end points are the raw first and last
// edgels, pieces are fitted by total least squares and their end points are the projections of
// the first and last edgels onto the fitted line (sub-pixel).
#pragma once

#include <cstdint>
#include <span>

namespace gestalt {

struct LineFitOptions {
  // Largest distance (px) of an edgel from the chord of its piece before the piece is split.
  // The reference uses 1.9 px on integer edgels; our edgels are sub-pixel, so a tighter
  // tolerance separates nearby directions better. Chosen on the York Urban train split.
  float split_tolerance_px = 1.0f;
  // Pieces with fewer edgels are not lines (reference: MIN 3 edgels).
  int min_edgels = 3;
  // Lines shorter than this (px, end point to end point) are dropped; chosen on York Urban.
  float min_length_px = 10.0f;
};

// Marks where the chain (x[i], y[i]), i in [0, n), is split: after the call, breaks[i] != 0 for
// the first and last edgel and for each split edgel; piece k runs from break k to break k+1
// (both ends included). Iterative Douglas-Peucker in left-first order; uses no extra memory.
void SplitChain(std::span<const float> x, std::span<const float> y, float tolerance_px,
                std::span<uint8_t> breaks);

// A fitted straight segment.
struct FittedLine {
  float x1 = 0, y1 = 0;  // start: projection of the first edgel
  float x2 = 0, y2 = 0;  // end: projection of the last edgel
  float rms = 0;         // root mean square distance of the edgels from the line, px
};

// Total least squares fit (principal axis of the edgel scatter) of the edgels [0, n).
FittedLine FitLineTls(std::span<const float> x, std::span<const float> y);

}  // namespace gestalt
