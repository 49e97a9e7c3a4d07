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
  }
  return "?";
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
