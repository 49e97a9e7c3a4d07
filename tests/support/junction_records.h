// Copies of the junction stores' rows (engine/junctions.h) as plain values, for comparing the
// output of two runs of the grouper column by column, and for prefix checks across budgets.
#pragma once

#include <bit>
#include <cstdint>
#include <ostream>
#include <vector>

#include "engine/junctions.h"

namespace gestalt::testing {

// One junction with every column of its store (kLines line / end slots).
template <int kLines>
struct JunctionRecord {
  uint32_t line[kLines] = {};
  uint8_t end[kLines] = {};
  float x = 0, y = 0, gap = 0, acc = 0, sig = 0;
};

inline bool SameBits(float u, float v) {
  return std::bit_cast<uint32_t>(u) == std::bit_cast<uint32_t>(v);
}

// Every column but the line slots: these are relinked to a new piece when a line is split
// later (engine/line_grouping.cc, Split), so only they may change once a junction exists.
template <int kLines>
bool SameExceptLines(const JunctionRecord<kLines>& a, const JunctionRecord<kLines>& b) {
  for (int k = 0; k < kLines; ++k) {
    if (a.end[k] != b.end[k]) return false;
  }
  return SameBits(a.x, b.x) && SameBits(a.y, b.y) && SameBits(a.gap, b.gap) &&
         SameBits(a.acc, b.acc) && SameBits(a.sig, b.sig);
}

// Bit-identical, floats by their bit patterns.
template <int kLines>
bool operator==(const JunctionRecord<kLines>& a, const JunctionRecord<kLines>& b) {
  for (int k = 0; k < kLines; ++k) {
    if (a.line[k] != b.line[k]) return false;
  }
  return SameExceptLines(a, b);
}

template <int kLines>
std::ostream& operator<<(std::ostream& os, const JunctionRecord<kLines>& j) {
  os << "{";
  for (int k = 0; k < kLines; ++k) {
    os << (k ? ", " : "") << "line " << j.line[k] << " end " << static_cast<int>(j.end[k]);
  }
  return os << " at (" << j.x << ", " << j.y << ") gap " << j.gap << " acc " << j.acc << " sig "
            << j.sig << "}";
}

template <typename Id, int kLines>
std::vector<JunctionRecord<kLines>> RecordsOf(const JunctionStore<Id, kLines>& store) {
  std::vector<JunctionRecord<kLines>> out;
  out.reserve(store.Size());
  for (uint32_t i = 0; i < store.Size(); ++i) {
    const Id id(i);
    JunctionRecord<kLines> r;
    for (int k = 0; k < kLines; ++k) {
      r.line[k] = store.line(id, k).value;
      r.end[k] = static_cast<uint8_t>(store.end(id, k));
    }
    r.x = store.x(id);
    r.y = store.y(id);
    r.gap = store.gap(id);
    r.acc = store.acc(id);
    r.sig = store.sig(id);
    out.push_back(r);
  }
  return out;
}

// All three junction stores of one grouper.
struct JunctionRecords {
  std::vector<JunctionRecord<2>> collinearities;
  std::vector<JunctionRecord<2>> l_junctions;
  std::vector<JunctionRecord<3>> t_junctions;
  bool operator==(const JunctionRecords&) const = default;
};

template <typename Grouper>
JunctionRecords JunctionRecordsOf(const Grouper& g) {
  return {RecordsOf(g.collinearities()), RecordsOf(g.l_junctions()), RecordsOf(g.t_junctions())};
}

}  // namespace gestalt::testing
