// Line junctions: collinearities, L-junctions and T-junctions (reference vs3-algorithms.md
// section 4), each in its own struct-of-arrays store with its own typed id, plus the per-line-
// end adjacency the growth policy and the duplicate tests read.
//
// Conventions: line ends are 0 = START, 1 = END; sides are 0 = LEFT, 1 = RIGHT (of the
// normal (-dy, dx), see engine/search_lines.h). Points are in pixel coordinates.
// Accidentalness `acc` is the chance that the configuration arose by accident (lower is
// better; junctions are ranked by it), significance sig = -ln acc.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/ids.h"

namespace gestalt {

using CollinearityId = TypedId<struct CollinearityTag>;
using LJunctionId = TypedId<struct LJunctionTag>;
using TJunctionId = TypedId<struct TJunctionTag>;

// kE: an ellipse vertex and a line end (reference 4.5); kApex: two line ends converging at an
// angle below the collinearity angle to a point in front of both (ours: the sharp tip of a
// cone, which the reference's classification drops; see engine/line_grouping.h).
enum class JunctionType : uint8_t { kCollinearity = 0, kL = 1, kT = 2, kE = 3, kApex = 4 };
const char* JunctionTypeName(JunctionType t);  // "collinear", "L", "T", "E", "apex"

// Columns shared by the three stores. `line[k]`, `end[k]` are the lines and the ends at the
// junction: collinearity (line 0 the longer one), L (k = LEFT / RIGHT arm), T (0 = pole,
// 1 = left bar, 2 = right bar; the bars' ends are the split point's).
template <typename Id, int kLines>
class JunctionStore {
 public:
  using IdType = Id;
  void Reserve(std::size_t n) {
    for (auto& c : line_) c.reserve(n);
    for (auto& c : end_) c.reserve(n);
    for (auto* c : {&x_, &y_, &acc_, &sig_, &gap_}) c->reserve(n);
  }
  void Clear() {
    for (auto& c : line_) c.clear();
    for (auto& c : end_) c.clear();
    for (auto* c : {&x_, &y_, &acc_, &sig_, &gap_}) c->clear();
  }
  Id Append(const uint32_t (&lines)[kLines], const uint8_t (&ends)[kLines], float x, float y,
            float gap, float acc, float sig) {
    const Id id(Size());
    for (int k = 0; k < kLines; ++k) {
      line_[k].push_back(lines[k]);
      end_[k].push_back(ends[k]);
    }
    x_.push_back(x);
    y_.push_back(y);
    gap_.push_back(gap);
    acc_.push_back(acc);
    sig_.push_back(sig);
    return id;
  }
  uint32_t Size() const { return static_cast<uint32_t>(x_.size()); }
  LineId line(Id id, int k) const { return LineId(line_[k][id.value]); }
  int end(Id id, int k) const { return end_[k][id.value]; }
  void set_line(Id id, int k, LineId l) { line_[k][id.value] = l.value; }
  float x(Id id) const { return x_[id.value]; }
  float y(Id id) const { return y_[id.value]; }
  float gap(Id id) const { return gap_[id.value]; }
  float acc(Id id) const { return acc_[id.value]; }
  float sig(Id id) const { return sig_[id.value]; }
  std::vector<std::size_t> ColumnSizes() const {
    std::vector<std::size_t> s;
    for (const auto& c : line_) s.push_back(c.size());
    for (const auto& c : end_) s.push_back(c.size());
    for (const auto* c : {&x_, &y_, &acc_, &sig_, &gap_}) s.push_back(c->size());
    return s;
  }

 private:
  std::vector<uint32_t> line_[kLines];
  std::vector<uint8_t> end_[kLines];
  std::vector<float> x_, y_, acc_, sig_, gap_;
};

using CollinearityStore = JunctionStore<CollinearityId, 2>;
using LJunctionStore = JunctionStore<LJunctionId, 2>;
using TJunctionStore = JunctionStore<TJunctionId, 3>;
// Apex: line 0 and line 1 with their ends at the tip; gap = the larger distance of an end from
// the tip; no links (the growth policy and the closures do not see apexes).
using ApexId = TypedId<struct ApexTag>;
using ApexStore = JunctionStore<ApexId, 2>;

using EJunctionId = TypedId<struct EJunctionTag>;
// E-junctions (reference 4.5): a line end attached to a vertex of an ellipse. `line` is the
// ORIGINAL line (LineGrouper::original): the piece at `end` is found with
// LineGrouper::PieceAt, so a later T-split of the line needs no relinking. `ellipse` indexes
// the grouper's ellipses (LineGrouper::ellipse). At most one per (line, ellipse) pair.
// Each E-junction is on two intrusive lists: its ellipse's and its line's.
class EJunctionStore {
 public:
  void Reserve(std::size_t n, std::size_t lines, std::size_t ellipses);
  void Reset(uint32_t lines, uint32_t ellipses);
  EJunctionId Append(uint32_t line, int end, uint32_t ellipse, int vertex, float x, float y,
                     float gap_line, float gap_axis);
  uint32_t Size() const { return static_cast<uint32_t>(x_.size()); }
  uint32_t line(EJunctionId j) const { return line_[j.value]; }
  int end(EJunctionId j) const { return end_[j.value]; }
  uint32_t ellipse(EJunctionId j) const { return ellipse_[j.value]; }
  int vertex(EJunctionId j) const { return vertex_[j.value]; }  // 0 = LEFT, 1 = RIGHT
  float x(EJunctionId j) const { return x_[j.value]; }
  float y(EJunctionId j) const { return y_[j.value]; }
  float gap_line(EJunctionId j) const { return gap_line_[j.value]; }  // |along the line|
  float gap_axis(EJunctionId j) const { return gap_axis_[j.value]; }  // |along the axis|
  // Lists: first E-junction of an ellipse / a line, then next_of_*; kInvalid ends them.
  EJunctionId first_of_ellipse(uint32_t e) const { return EJunctionId(ellipse_head_[e]); }
  EJunctionId next_of_ellipse(EJunctionId j) const { return EJunctionId(next_ellipse_[j.value]); }
  EJunctionId first_of_line(uint32_t l) const { return EJunctionId(line_head_[l]); }
  EJunctionId next_of_line(EJunctionId j) const { return EJunctionId(next_line_[j.value]); }
  int count(uint32_t ellipse, int vertex) const { return count_[2 * ellipse + vertex]; }
  bool Has(uint32_t line, uint32_t ellipse) const;
  std::vector<std::size_t> ColumnSizes() const;

 private:
  std::vector<uint32_t> line_, ellipse_, next_ellipse_, next_line_;
  std::vector<uint8_t> end_, vertex_;
  std::vector<float> x_, y_, gap_line_, gap_axis_;
  std::vector<uint32_t> ellipse_head_, line_head_;
  std::vector<uint16_t> count_;
};

// Per line end (index 2 * line + end): the junctions there, as an intrusive singly linked
// list in one pool (no per-end heap objects), plus counters for the growth policy.
class LineEndLinks {
 public:
  struct Link {
    JunctionType type;
    uint8_t side;         // L: the side (LEFT / RIGHT arm) this end takes; else 0
    uint8_t partner_end;  // the other line's end at the junction
    uint32_t junction;    // id in the type's store
    uint32_t partner;     // the other line (T: for the pole, the left bar)
    uint32_t next;        // next link of the same end, kNone at the tail
  };
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  void Reserve(std::size_t line_ends, std::size_t links);
  void Clear();
  // Adds room for the ends of lines up to `lines` (split pieces are appended).
  void GrowTo(uint32_t lines);
  void Add(uint32_t line, int end, const Link& link);
  // Moves every link of (from, end) to (to, end), e.g. END links to a split's new piece.
  void MoveEnd(uint32_t from, uint32_t to, int end);

  uint32_t head(uint32_t line, int end) const { return head_[2 * line + end]; }
  const Link& link(uint32_t i) const { return links_[i]; }
  Link& mutable_link(uint32_t i) { return links_[i]; }
  int collinearities(uint32_t line, int end) const { return n_coll_[2 * line + end]; }
  int l_junctions(uint32_t line, int end, int side) const {
    return n_l_[2 * (2 * line + end) + side];
  }
  bool has_t(uint32_t line, int end) const { return has_t_[2 * line + end] != 0; }
  void set_t(uint32_t line, int end) { has_t_[2 * line + end] = 1; }
  // Is there a collinearity or L-junction between (line, end) and `other` (any end)?
  bool Linked(uint32_t line, int end, uint32_t other) const;
  uint32_t LinkCount() const { return static_cast<uint32_t>(links_.size()); }

 private:
  std::vector<uint32_t> head_;
  std::vector<uint16_t> n_coll_;
  std::vector<uint16_t> n_l_;
  std::vector<uint8_t> has_t_;
  std::vector<Link> links_;
};

}  // namespace gestalt
