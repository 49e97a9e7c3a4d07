// GestaltTree: the anytime loop for the whole cube branch of the Gestalt tree. The line
// grouper grows search lines one step per cycle; every junction it reports travels up at once,
// in the same cycle, through one principle per Gestalt type:
//
//   L-junction / collinearity ─► closures ─► rectangles ─► flaps ─► cubes
//   L-junction ──────────────────────────────────────────────────► cubes (closing a flap)
//   E-junction ─► (extended ellipses) ─► cylinders, cones
//   apex / L-junction ─────────────────► cones
//
// Each principle creates its hypotheses, ranks them by significance and masks the weaker of
// overlapping ones (incrementally, so after every growth step the masking is that of all
// hypotheses so far); closures' line-ownership masking is order-dependent and is redone at the
// end of every Run(). Single-threaded and deterministic: same lines, seed and cycles
// give the same Gestalts. Reference: vs3-algorithms.md sections 5-8 and 10.
#pragma once

#include <cstdint>
#include <functional>

#include "engine/closures.h"
#include "engine/cones.h"
#include "engine/cubes.h"
#include "engine/cylinders.h"
#include "engine/ellipse_verdicts.h"
#include "engine/flaps.h"
#include "engine/line_grouping.h"
#include "engine/rectangles.h"
#include "engine/status.h"

namespace gestalt {

struct GestaltOptions {
  LineGroupingOptions lines;
  ClosureOptions closures;
  RectangleOptions rectangles;
  FlapOptions flaps;
  CubeOptions cubes;
  CylinderOptions cylinders;
  ConeOptions cones;
  EllipseVerdictOptions verdicts;
  Status Validate() const;
};

// What an observer of the tree sees: one new hypothesis, as it is created (a junction after
// the principles above it have reacted to it; a closure, rectangle, flap or cube the moment it
// is stored, with its masking still open to change). `id` indexes the type's store.
enum class GestaltType : uint8_t {
  kCollinearity,
  kLJunction,
  kTJunction,
  kClosure,
  kRectangle,
  kFlap,
  kCube,
  kEJunction,
  kApex,
  kCylinder,
  kCone
};
const char* GestaltTypeName(GestaltType t);  // "collinear", "L", "T", "closure", ...
struct GestaltEvent {
  GestaltType type;
  uint32_t id;
};
// Called on the tree's thread, between growth steps; it may read the tree but not change it.
using GestaltObserver = std::function<void(const GestaltEvent&)>;

struct GestaltCounts {
  uint32_t closures = 0;
  uint32_t rectangles = 0;
  uint32_t flaps = 0;
  uint32_t cubes = 0;
  uint32_t cylinders = 0;
  uint32_t cones = 0;
  uint64_t closure_searches = 0;
};

// Room for one frame's Gestalts, reserved up front (GestaltTree::Reserve) so that a stream's
// frames allocate nothing after the warm-up -- also a frame with more lines or hypotheses than
// any before it (a tree otherwise grows its stores the first time a frame needs more). Each
// count is of one frame; zero reserves nothing of that kind. Buffers sized by the image (the
// search index's pixel and cell tables, the edge and outline maps) are not here: the first
// Prepare() at an image size allocates them (a stream's warm-up frame).
//
// Defaults, for 640 x 480 frames: 2 x the largest count over every frame of the rendered sets
// shared/data/synth/{playground-seq,playground,clutter} at 100000 cycles (about 250 ms of
// grouping here), rounded up, measured by `bench/engine_capacity_survey 100000 DIR...`
// (GestaltTree::Used()); the largest counts are in the comments (the hypotheses' rerun with
// the junctions' colour factor, which makes closures cheaper). 35000 cycles and a 20 ms
// budget reach at most half of each default; a 350 ms budget (about 180000 cycles) goes up to
// 30 % past the junction, link and overflow defaults on clutter, where a few frames (4 of 100
// in one run) then grow a store once. Reserved, they take 7.6 MB of heap per tree (closure
// steps 1.6 MB, the per-line stores 2.0 MB), which becomes resident only as frames fill it:
// the peak RSS of a 20 ms stream rose by under 1 MB. Fixed, not scaled by the image size:
// lines and hypotheses follow a scene's clutter more than its pixel count (set them for larger
// frames).
struct GestaltCapacity {
  LineGroupingCapacity grouping = {
      .lines = 2500,            // 1219 (clutter)
      .line_pieces = 2500,      // 1243
      .collinearities = 12000,  // 5785
      .l_junctions = 17000,     // 8371
      .t_junctions = 750,       // 356
      .e_junctions = 1536,      // 731 (clutter, with cap candidates)
      .apexes = 1024,
      .ellipses = 384,          // 178 (clutter, with cap candidates)
      .line_end_links = 42000,  // 20840
      .step_hits = 96,          // 44
      .overflow_words = 88000,  // 43010 (0.7 MB)
  };
  uint32_t closures = 5000;        // 2481
  uint32_t closure_steps = 68000;  // 33616: lines of all closures together
  // Lines of one closure (the search's path buffers): ClosureOptions::max_lines bounds it.
  uint32_t closure_lines = 24;
  uint32_t closure_heap = 1536;     // 755: entries of one closure search's heap at once
  uint32_t rectangles = 830;        // 412
  uint32_t rectangle_keys = 2200;   // 1078: corner sets tested for duplicates (>= rectangles)
  uint32_t flaps = 1150;            // 572
  uint32_t cubes = 620;             // 306
  uint32_t cube_keys = 490;         // 243: three-flap cubes tested for duplicates
  uint32_t cube_candidates = 2000;  // 985: flap corners waiting for a closing L-junction
  uint32_t cylinders = 1100;        // 523 (clutter, with cap candidates)
  uint32_t cylinder_keys = 30000;   // 14718: pairs of E-junctions and chain ends tried (way 2)
  uint32_t rim_arcs = 1024;         // 425 (clutter): arcs that may be a cap's rim (way 4)
  uint32_t cones = 256;
};

class GestaltTree {
 public:
  // Makes room for frames within `capacity` in every store, duplicate table and scratch
  // buffer of the tree, its line grouper and its formers; results do not change. Call it
  // before or between frames; it never shrinks, and Prepare() keeps the room.
  void Reserve(const GestaltCapacity& capacity);
  // What this frame has needed so far (store sizes, peaks of the scratch buffers): the
  // maxima of Used() over a set of frames are what GestaltCapacity's defaults come from.
  GestaltCapacity Used() const;

  // `ellipses` (optional): the frame's ellipses, for the cylinder and cone branch; without
  // them only cones with drawn bases (engine/cones.h, way 2) can be found. `arcs` (optional):
  // the frame's arcs, for drums from their rims (engine/cylinders.h, way 4). Both must
  // outlive the frame's Run() calls.
  void Prepare(const LineStore& lines, const EdgeSegmentStore& segments,
               const LowLevelSummary& low_level, const GestaltOptions& options,
               const EllipseStore* ellipses = nullptr, const EdgeMapView& gradient = {},
               const ArcStore* arcs = nullptr);
  // The whole frame of the low-level stage: its lines, segments, summary, ellipses and arcs.
  void Prepare(const LowLevelFrame& frame, const GestaltOptions& options) {
    Prepare(frame.lines(), frame.segments(), frame.summary(), options, &frame.ellipses(),
            frame.edge_map(), &frame.arcs());
  }
  // Grows until the budget is spent or nothing can grow; cycles count across calls. A time
  // budget covers the cylinders formed from the ellipses before the first growth step (at the
  // first call) as well as the loop. The observer sees every new hypothesis of every type
  // (GestaltEvent).
  const LineGroupingSummary& Run(const Budget& budget, const GestaltObserver& observer = {});

  const LineGrouper& grouper() const { return grouper_; }
  const ClosureStore& closures() const { return closures_.closures(); }
  const RectangleStore& rectangles() const { return rectangles_.rectangles(); }
  const FlapStore& flaps() const { return flaps_.flaps(); }
  const CubeStore& cubes() const { return cubes_.cubes(); }
  const CylinderStore& cylinders() const { return cylinders_.cylinders(); }
  const ConeStore& cones() const { return cones_.cones(); }
  GestaltCounts counts() const;
  // The ellipses' verdicts after the cylinders so far (engine/ellipse_verdicts.h): which of
  // the registered ellipses the frame reports. Computed on each call; reuses `out`'s room.
  void JudgeEllipses(EllipseVerdicts& out) const {
    gestalt::JudgeEllipses(grouper_, cylinders(), verdict_options_, out, ellipses_, gradient_,
                           min_body_shading_);
  }

 private:
  void Propagate(const JunctionEvent& e, const GestaltObserver& observer);
  LineGrouper grouper_;
  const ArcStore* arcs_ = nullptr;
  ClosureFormer closures_;
  RectangleFormer rectangles_;
  FlapFormer flaps_;
  CubeFormer cubes_;
  CylinderFormer cylinders_;
  ConeFormer cones_;
  std::vector<uint8_t> edge_map_;  // per pixel: an edgel lies here (cubes' way 4)
  std::vector<ClosureId> new_closures_;
  std::vector<RectangleId> new_rectangles_;
  std::vector<FlapId> new_flaps_;
  std::vector<CubeId> new_cubes_;
  std::vector<CylinderId> new_cylinders_;
  std::vector<uint8_t> weak_cylinders_;  // per cylinder: stands on a cap candidate
  EllipseVerdictOptions verdict_options_;
  const EllipseStore* ellipses_ = nullptr;  // the frame's, as given to Prepare()
  EdgeMapView gradient_;                    // the frame's, as given to Prepare()
  double min_body_shading_ = 0;             // CylinderOptions::min_body_shading
  bool silhouettes_done_ = false;           // cylinders' way 3 ran for this frame
  std::vector<ConeId> new_cones_;
};

}  // namespace gestalt
