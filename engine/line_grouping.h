// LineGrouper: the anytime core for lines -- search lines grow one step per cycle in the
// SearchLineIndex, and every intersection they find is classified at once into a collinearity,
// an L-junction or a T-junction (with the T's line split), before the next step.
//
// Reference: vs3-algorithms.md 3.3 (search lines), 3.4 (growth policy GROW_SMART), 4.1-4.4
// (classification, splitting, acceptance, geometry, significance), DESIGN.md (anytime
// contract). Single-threaded and deterministic: the same lines, seed and number of cycles give
// the same junctions, byte for byte. Run() may be called again to continue growing; more cycles
// only add junctions (and split lines), never remove them.
//
// Decisions where the reference is weak (each marked in the .cc):
// - normals are as long as their line (L2), tangents run to the image border (L0/L1);
// - an L-junction must not lie more than LineGroupingOptions::max_behind_px behind either end
//   (the reference's commented-out rule; quirk 2), except a T candidate's bar, which may run
//   on past the corner by up to min_bar_px (its piece beyond would be too short for a T);
// - the colour factor of L-junctions and collinearities (4.4, quirk 10) on grey levels: the
//   chance that two random grey levels lie within col of each other, 2 col / 256, where the
//   reference takes the chance for two RGB colours; side greys are sampled as the reference
//   samples side colours, but walk out at most kSideReachPx;
// - lines are drawn by rank among the original lines; split pieces defer to their original,
//   which owns the search lines (reference 3.4 step 5, quirk 11);
// - ellipses (when given) register four search lines each (3.3) and take their share of the
//   cycles (3.4 step 1) from a PRNG stream of their own, so that the lines grow in the same
//   order with or without them; their vertex choice favours the vertex with FEWER
//   E-junctions, as for line ends (quirk 1);
// - an E-junction needs the line to cross the major axis at min_ejunction_angle or more, its
//   end within max_ejunction_gap of the crossing and its far end outside the ellipse;
// - two line ends whose tangents converge at less than the collinearity angle to a point in
//   front of both (the reference drops them: not collinear, since the tangents do not face
//   each other, and not an L) form an apex, the tip of a cone; apexes have no links, so the
//   growth policy and the closures do not see them.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/ellipses.h"
#include "engine/junctions.h"
#include "engine/lines.h"
#include "engine/low_level.h"
#include "engine/search_index.h"
#include "engine/search_lines.h"
#include "engine/segments.h"
#include "engine/status.h"

namespace gestalt {

struct LineGroupingOptions {
  uint64_t seed = 1;  // growth-order PRNG seed: same seed + cycles => same output
  // Collinearity vs L-junction: undirected angle below this (rad) is collinear (reference 4.1).
  double collinear_angle = 0.5235987755982988;  // pi / 6
  // A T-junction's bar pieces must both be at least this long (px; reference MIN_LINE_LENGTH).
  double min_bar_px = 3.0;
  // Quirk 2: an L-junction's corner may lie at most this far behind either line end (px).
  double max_behind_px = 2.0;
  // Length of the normal search lines as a multiple of their line's length (L2: 1).
  double normal_length_factor = 1.0;
  // Hops along connected junctions per cycle at most (reference 3.4 step 4 has no bound; the
  // bound only guards against cycling forever on a closed chain).
  int max_hops = 32;
  // ExtendEnd (reference 3.4 step 5): an end grows its tangent with odds t : 1 against its two
  // normals together, t = tangent_odds + [a T-junction at the end]; the reference's is 1.
  // At 2 cubes come sooner in cycles (playground-seq 241 -> 280 true cubes at 4000 cycles),
  // but tangents find more junctions per cycle, which the tree pays for, so in milliseconds
  // little is left and false cubes rise (docs/RESULTS.md, "Tangent odds").
  int tangent_odds = 1;
  // Ellipse search lines are this multiple of the semi-major axis long (reference 3.3: a/2).
  double ellipse_line_factor = 0.5;
  // E-junctions: the line meets the major axis at this angle (rad) or more -- the cone's
  // geometry check (reference 9.3) allows sides up to 1.3 rad from the axis normal, i.e.
  // pi/2 - 1.3 = 0.27 rad from the axis.
  double min_ejunction_angle = 0.27;
  // The line's end lies at most this multiple of the semi-major axis before the crossing
  // (the tangents of lines far away cross the axis everywhere) and at most
  // max_ejunction_behind of it past the crossing (a line through the ellipse is no side).
  double max_ejunction_gap = 1.0;
  double max_ejunction_behind = 0.25;
  // Apexes: the two lines converge at min_apex_angle (rad) or more -- below it they are the
  // parallel sides of a cylinder or a band -- and their ends lie at most
  // max(min_apex_gap_px, max_apex_gap x the shorter line's length) before the tip (a
  // rendered cone's sides stop 1-4 px short of its 1-px tip).
  double min_apex_angle = 0.05;
  double min_apex_gap_px = 4.0;
  double max_apex_gap = 0.2;
  // The colour factor of L-junctions and collinearities (reference 4.4 f_col, quirk 10: the
  // L1 build had it on), on the grey levels beside the lines: two arms that bound one region
  // of one grey are less likely an accident. Needs the frame's grey image (Prepare's `image`);
  // without one, or when off, f_col = 1.
  bool grey_factor = true;
  // Decision: f_col is at least this. The greys beside the lines of one scene are not
  // uniformly random (one light, one palette), so the uniform model overstates how unlikely a
  // small difference is; the floor caps the factor's effect at about 3x. Measured at 35000
  // cycles (docs/RESULTS.md, "Colour factor"): without a floor, playground-seq's cubes fall
  // from 346 to 340; 0.2-0.5 keep them (0.1: 345) and add 6-10 true cubes on clutter.
  double min_grey_factor = 0.3;
  Status Validate() const;
};

// How long Run() may grow: a wall-clock budget, a number of cycles, or both (whichever ends
// first). Negative means "no limit of that kind".
struct Budget {
  double ms = -1;
  int64_t cycles = -1;
  static Budget Milliseconds(double ms) { return {ms, -1}; }
  static Budget Cycles(int64_t n) { return {-1, n}; }
};

enum class StopReason : uint8_t { kTime, kCycles, kExhausted };
const char* StopReasonName(StopReason r);

struct LineGroupingSummary {
  StopReason stop = StopReason::kExhausted;
  int64_t cycles = 0;         // growth cycles run so far (all Run() calls)
  int64_t idle_cycles = 0;    // cycles whose chosen end had nothing left to grow
  int64_t steps = 0;          // search-line steps (pixels drawn, corner pixels included)
  int64_t intersections = 0;  // admissible hits reported by the index
  uint32_t collinearities = 0;
  uint32_t l_junctions = 0;
  uint32_t t_junctions = 0;
  uint32_t e_junctions = 0;
  uint32_t apexes = 0;
  uint32_t lines = 0;     // after splits
  uint32_t ellipses = 0;  // registered (unmasked ellipses of the frame)
  uint32_t splits = 0;
  uint32_t search_lines = 0;
  uint32_t growable = 0;  // search lines that can still grow
  std::size_t index_bytes = 0;
  double elapsed_ms = 0;  // wall clock of the last Run()
};

// Room in the grouper's stores and scratch for one frame (LineGrouper::Reserve): a frame
// within every count allocates nothing, however many frames before it were smaller. Zero
// reserves nothing of that kind. GestaltCapacity (engine/gestalt_tree.h) holds the defaults.
struct LineGroupingCapacity {
  // Lines per frame, as the low-level stage hands them over. Derived from it: 7 search lines
  // per line and the index's per-search-line cache, and what Prepare() itself reserves for a
  // frame of that many lines -- 3 x lines + 16 pieces (each line end takes at most one
  // T-junction, so a line becomes at most 3 pieces), 4 line ends and 16 links per line.
  uint32_t lines = 0;
  // Lines after T-junction splits (pieces): the per-piece columns and line ends.
  uint32_t line_pieces = 0;
  uint32_t collinearities = 0;
  uint32_t l_junctions = 0;
  uint32_t t_junctions = 0;
  uint32_t e_junctions = 0;
  uint32_t apexes = 0;
  // Unmasked ellipses per frame (4 search lines each).
  uint32_t ellipses = 0;
  // Junction links of all line ends (2 per collinearity and L-junction, 3 per T-junction).
  uint32_t line_end_links = 0;
  // Search lines hit by one growth step (before duplicates are dropped).
  uint32_t step_hits = 0;
  // 64-bit words of the search index's overflow bins: each index cell crossed by more search
  // lines than it has slots takes a bin of one bit per search line of the frame.
  uint32_t overflow_words = 0;
};

struct JunctionEvent {
  JunctionType type;
  uint32_t id;  // in the type's store
};
// Sees every new junction as it is created (in creation order), between growth steps --
// except the collinearity (or L) that joins the two pieces of a split line, which the
// reference creates "without informing anyone" (vs3-algorithms.md 4.1).
using JunctionObserver = std::function<void(const JunctionEvent&)>;

class LineGrouper {
 public:
  // Copies the frame's lines and registers their search lines. Edgels are read from
  // `segments` (for refitting split pieces), which must outlive the grouper's use.
  // `ellipses` (optional): the frame's ellipses; the unmasked ones register their search
  // lines, in the store's rank order. It need not outlive Prepare().
  // `image` (optional): the frame's edge map and grey image, for the colour factor
  // (LineGroupingOptions::grey_factor); its buffers must outlive the grouper's use.
  void Prepare(const LineStore& lines, const EdgeSegmentStore& segments,
               const LowLevelSummary& low_level, const LineGroupingOptions& options,
               const EllipseStore* ellipses = nullptr, const EdgeMapView* image = nullptr);

  // Grows until the budget is spent or nothing can grow. Cycles count across calls.
  const LineGroupingSummary& Run(const Budget& budget, const JunctionObserver& observer = {});

  // Makes room for frames within `capacity` (see LineGroupingCapacity), before or between
  // frames; results do not change. Never shrinks, and Prepare() keeps the room.
  void Reserve(const LineGroupingCapacity& capacity);
  // What this frame has needed so far: each store's size, the peak of the scratch buffers.
  // Reserve(Used()) makes the frame run again allocation-free.
  LineGroupingCapacity Used() const;

  const LineStore& lines() const { return lines_; }
  const CollinearityStore& collinearities() const { return coll_; }
  const LJunctionStore& l_junctions() const { return ljct_; }
  const TJunctionStore& t_junctions() const { return tjct_; }
  const EJunctionStore& e_junctions() const { return ejct_; }
  const ApexStore& apexes() const { return apex_; }
  // Registered ellipses: geometry and the id in the frame's EllipseStore.
  uint32_t ellipse_count() const { return static_cast<uint32_t>(ellipses_.size()); }
  const Ellipse& ellipse(uint32_t e) const { return ellipses_[e]; }
  EllipseId ellipse_id(uint32_t e) const { return ellipse_ids_[e]; }
  float ellipse_score(uint32_t e) const { return ellipse_scores_[e]; }
  // A cap candidate (EllipseOptions::cap_partial): for the cylinder formers only. The
  // reported ellipses come first: 0 .. reported_ellipse_count() - 1.
  bool ellipse_cap_only(uint32_t e) const { return (ellipse_flags_[e] & kEllipseCapOnly) != 0; }
  // A strip (EllipseOptions::strips): fitted between two lines, with no arcs.
  bool ellipse_strip(uint32_t e) const { return (ellipse_flags_[e] & kEllipseStrip) != 0; }
  uint32_t reported_ellipse_count() const { return reported_ellipses_; }
  // The piece of an original line at its end (0 = START: the original itself; 1 = END: the
  // last piece of its split chain).
  uint32_t PieceAt(uint32_t original, int end) const;
  const SearchLineStore& search_lines() const { return search_; }
  const LineEndLinks& links() const { return links_; }
  const EdgeSegmentStore& segments() const { return *segments_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const LineGroupingSummary& summary() const { return summary_; }
  // The original line a piece came from (itself when never split).
  LineId original(LineId piece) const { return LineId(original_[piece.value]); }

 private:
  struct Vec {
    double x, y;
  };
  Vec Point(uint32_t line, int end) const;
  Vec Dir(uint32_t line) const;
  Vec Tangent(uint32_t line, int end) const;  // outward unit tangent at the end

  // Growth policy.
  uint64_t NextRandom();
  double Uniform();                 // [0, 1)
  uint32_t UniformInt(uint32_t n);  // [0, n)
  uint32_t ExpSelect(uint32_t max);
  int ChooseEnd(uint32_t original);
  void FollowEnd(uint32_t& original, int& end);
  void Cycle();
  void EllipseCycle();
  void Grow(SearchLineId id);
  void Exhausted(SearchLineId id);  // the search line can grow no more

  // Junctions.
  void Classify(SearchLineId growing, SearchLineId hit);
  bool CreateCollinearity(uint32_t i, int ei, uint32_t j, int ej, bool inform);
  // j_behind_px: how far the corner may lie behind j's end (default max_behind_px).
  bool CreateL(uint32_t i, int ei, uint32_t j, int ej, bool inform, double j_behind_px = -1);
  void CreateT(uint32_t pole_original, int pole_end, uint32_t bar_original);
  void OrdinaryJunction(uint32_t i, int ei, uint32_t j, int ej, double j_behind_px = -1);
  void CreateE(SearchLineId ellipse_line, SearchLineId line);
  void CreateApex(uint32_t i, int ei, uint32_t j, int ej);
  uint32_t Split(uint32_t piece, uint32_t edgel);
  void Refit(uint32_t line);
  // The mean grey on each side of a line (reference 3: side colours), into side_grey_;
  // SideGrey measures on first use (side 0 LEFT, 1 RIGHT; -1: none).
  void MeasureSides(uint32_t line);
  float SideGrey(uint32_t line, int side);
  // f_col for two side greys (either < 0: unknown, 1).
  double GreyFactor(float a, float b) const;
  // The side of line i that line j's far end (away from end ej) lies on: 0 LEFT, 1 RIGHT.
  int SideTowards(uint32_t i, int ei, uint32_t j, int ej) const;
  double Accidentalness(double x) const;  // 1 - exp(-x), clamped to [tiny, 1]
  void Inform(JunctionType t, uint32_t id);

  LineGroupingOptions options_;
  const EdgeSegmentStore* segments_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  double area_ = 1;
  double p_e_ = 0;
  LineStore lines_;
  EdgeMapView image_;                 // the frame's, as given to Prepare() (gray may be null)
  std::vector<float> side_grey_;      // per piece: mean grey LEFT, RIGHT (-1: none; -2: not yet)
  std::vector<uint32_t> original_;    // per piece: the original line
  std::vector<uint32_t> next_piece_;  // per piece: next piece along the chain, or kNone
  // Original lines, most significant first; the first active_ can still grow.
  std::vector<uint32_t> rank_;
  uint32_t active_ = 0;
  std::vector<uint8_t> growing_;  // per original line: its search lines that can still grow
  SearchLineStore search_;
  SearchLineIndex index_;
  CollinearityStore coll_;
  LJunctionStore ljct_;
  TJunctionStore tjct_;
  EJunctionStore ejct_;
  ApexStore apex_;
  std::vector<uint32_t> apex_head_, apex_next_;  // per original line / per apex end (2 a + k)
  LineEndLinks links_;
  std::vector<Ellipse> ellipses_;
  std::vector<EllipseId> ellipse_ids_;
  std::vector<float> ellipse_scores_;
  static constexpr uint8_t kEllipseCapOnly = 1, kEllipseStrip = 2;
  std::vector<uint8_t> ellipse_flags_;  // per registered ellipse: kEllipseCapOnly | kEllipseStrip
  uint32_t reported_ellipses_ = 0;
  uint32_t ellipse_base_ = 0;           // search-line id of ellipse 0's first search line
  std::vector<uint32_t> ellipse_rank_;  // registered ellipses; the first active_ellipses_ grow
  uint32_t active_ellipses_ = 0;
  std::vector<uint8_t> ellipse_growing_;  // per ellipse: its search lines that can still grow
  uint64_t ellipse_rng_state_ = 0;
  bool ellipse_stream_ = false;  // NextRandom() draws from ellipse_rng_state_
  std::vector<SearchLineId> hits_;
  std::size_t peak_hits_ = 0;  // the most hits_ held since Prepare()
  uint64_t rng_state_ = 0;
  const JunctionObserver* observer_ = nullptr;
  LineGroupingSummary summary_;
};

}  // namespace gestalt
