#include "engine/junctions.h"

#include "kernels/check.h"

namespace gestalt {

const char* JunctionTypeName(JunctionType t) {
  switch (t) {
    case JunctionType::kCollinearity:
      return "collinear";
    case JunctionType::kL:
      return "L";
    case JunctionType::kT:
      return "T";
    case JunctionType::kE:
      return "E";
    case JunctionType::kApex:
      return "apex";
  }
  return "?";
}

void EJunctionStore::Reserve(std::size_t n, std::size_t lines, std::size_t ellipses) {
  for (auto* c : {&line_, &ellipse_, &next_ellipse_, &next_line_}) c->reserve(n);
  for (auto* c : {&end_, &vertex_}) c->reserve(n);
  for (auto* c : {&x_, &y_, &gap_line_, &gap_axis_}) c->reserve(n);
  line_head_.reserve(lines);
  ellipse_head_.reserve(ellipses);
  count_.reserve(2 * ellipses);
}

void EJunctionStore::Reset(uint32_t lines, uint32_t ellipses) {
  for (auto* c : {&line_, &ellipse_, &next_ellipse_, &next_line_}) c->clear();
  for (auto* c : {&end_, &vertex_}) c->clear();
  for (auto* c : {&x_, &y_, &gap_line_, &gap_axis_}) c->clear();
  line_head_.assign(lines, EJunctionId::kInvalid);
  ellipse_head_.assign(ellipses, EJunctionId::kInvalid);
  count_.assign(2 * static_cast<std::size_t>(ellipses), 0);
}

EJunctionId EJunctionStore::Append(uint32_t line, int end, uint32_t ellipse, int vertex, float x,
                                   float y, float gap_line, float gap_axis) {
  GESTALT_CHECK(line < line_head_.size() && ellipse < ellipse_head_.size());
  const EJunctionId id(Size());
  line_.push_back(line);
  ellipse_.push_back(ellipse);
  end_.push_back(static_cast<uint8_t>(end));
  vertex_.push_back(static_cast<uint8_t>(vertex));
  x_.push_back(x);
  y_.push_back(y);
  gap_line_.push_back(gap_line);
  gap_axis_.push_back(gap_axis);
  next_ellipse_.push_back(ellipse_head_[ellipse]);
  ellipse_head_[ellipse] = id.value;
  next_line_.push_back(line_head_[line]);
  line_head_[line] = id.value;
  ++count_[2 * ellipse + static_cast<uint32_t>(vertex)];
  return id;
}

bool EJunctionStore::Has(uint32_t line, uint32_t ellipse) const {
  for (uint32_t j = line_head_[line]; j != EJunctionId::kInvalid; j = next_line_[j]) {
    if (ellipse_[j] == ellipse) return true;
  }
  return false;
}

std::vector<std::size_t> EJunctionStore::ColumnSizes() const {
  return {line_.size(),      ellipse_.size(), next_ellipse_.size(),
          next_line_.size(), end_.size(),     vertex_.size(),
          x_.size(),         y_.size(),       gap_line_.size(),
          gap_axis_.size()};
}

void LineEndLinks::Reserve(std::size_t line_ends, std::size_t links) {
  head_.reserve(line_ends);
  n_coll_.reserve(line_ends);
  n_l_.reserve(2 * line_ends);
  has_t_.reserve(line_ends);
  links_.reserve(links);
}

void LineEndLinks::Clear() {
  head_.clear();
  n_coll_.clear();
  n_l_.clear();
  has_t_.clear();
  links_.clear();
}

void LineEndLinks::GrowTo(uint32_t lines) {
  const std::size_t ends = 2 * static_cast<std::size_t>(lines);
  if (head_.size() >= ends) return;
  head_.resize(ends, kNone);
  n_coll_.resize(ends, 0);
  n_l_.resize(2 * ends, 0);
  has_t_.resize(ends, 0);
}

void LineEndLinks::Add(uint32_t line, int end, const Link& link) {
  const std::size_t e = 2 * static_cast<std::size_t>(line) + static_cast<std::size_t>(end);
  GESTALT_CHECK(e < head_.size());
  Link l = link;
  l.next = head_[e];
  head_[e] = static_cast<uint32_t>(links_.size());
  links_.push_back(l);
  if (l.type == JunctionType::kCollinearity) ++n_coll_[e];
  if (l.type == JunctionType::kL) ++n_l_[2 * e + l.side];
}

void LineEndLinks::MoveEnd(uint32_t from, uint32_t to, int end) {
  const std::size_t f = 2 * static_cast<std::size_t>(from) + static_cast<std::size_t>(end);
  const std::size_t t = 2 * static_cast<std::size_t>(to) + static_cast<std::size_t>(end);
  // Append from's list in front of to's (to is a new piece: usually empty).
  uint32_t tail = head_[f];
  if (tail == kNone) return;
  while (links_[tail].next != kNone) tail = links_[tail].next;
  links_[tail].next = head_[t];
  head_[t] = head_[f];
  head_[f] = kNone;
  n_coll_[t] = static_cast<uint16_t>(n_coll_[t] + n_coll_[f]);
  n_coll_[f] = 0;
  for (int s = 0; s < 2; ++s) {
    n_l_[2 * t + s] = static_cast<uint16_t>(n_l_[2 * t + s] + n_l_[2 * f + s]);
    n_l_[2 * f + s] = 0;
  }
  has_t_[t] = static_cast<uint8_t>(has_t_[t] | has_t_[f]);
  has_t_[f] = 0;
}

bool LineEndLinks::Linked(uint32_t line, int end, uint32_t other) const {
  for (uint32_t i = head(line, end); i != kNone; i = links_[i].next) {
    const Link& l = links_[i];
    if (l.partner == other &&
        (l.type == JunctionType::kCollinearity || l.type == JunctionType::kL)) {
      return true;
    }
  }
  return false;
}

}  // namespace gestalt
