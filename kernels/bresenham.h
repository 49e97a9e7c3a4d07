// Dense ("4-connected") Bresenham lines in closed form.
//
// A search line starts at an integer pixel and runs along an integer direction (dx, dy). Its
// pixels are indexed by the major coordinate i = 0, 1, 2, ...: pixel i is
// origin + i * major_unit + m(i) * minor_unit with m(i) = floor((2 i dmin + dmaj) / (2 dmaj)),
// the nearest minor offset (ties up). When m(i) != m(i-1), step i first draws the "corner"
// pixel at major i-1, minor m(i), so two crossing lines always share a pixel (reference
// vs3-algorithms.md 3.2: dense lines). Closed form lets the index test in O(1) whether a line
// has drawn a pixel, without storing its pixels.
#pragma once

#include <cstdint>
#include <cstdlib>

namespace gestalt {

struct DenseLine {
  int32_t x0 = 0, y0 = 0;  // origin pixel
  int32_t dmaj = 0;        // |major component| of the direction (> 0 unless degenerate)
  int32_t dmin = 0;        // |minor component|
  int8_t smaj = 1;         // sign along the major axis
  int8_t smin = 1;         // sign along the minor axis (0 when dmin == 0)
  bool x_major = true;

  // A line from (x0, y0) along the integer direction (dx, dy), not both 0.
  static DenseLine Make(int32_t x0, int32_t y0, int32_t dx, int32_t dy) {
    DenseLine l;
    l.x0 = x0;
    l.y0 = y0;
    const int32_t ax = std::abs(dx), ay = std::abs(dy);
    l.x_major = ax >= ay;
    l.dmaj = l.x_major ? ax : ay;
    l.dmin = l.x_major ? ay : ax;
    const int32_t maj = l.x_major ? dx : dy;
    const int32_t mnr = l.x_major ? dy : dx;
    l.smaj = static_cast<int8_t>(maj < 0 ? -1 : 1);
    l.smin = static_cast<int8_t>(mnr < 0 ? -1 : (mnr > 0 ? 1 : 0));
    if (l.dmaj == 0) l.dmaj = 1;  // degenerate: a single pixel
    return l;
  }

  // Minor offset at major index i >= 0.
  int64_t Minor(int64_t i) const {
    return (2 * i * dmin + dmaj) / (2 * static_cast<int64_t>(dmaj));
  }

  // Pixel at major index i with minor offset m.
  void PixelAt(int64_t i, int64_t m, int32_t& x, int32_t& y) const {
    const int64_t a = i * smaj;
    const int64_t b = m * smin;
    x = static_cast<int32_t>(x0 + (x_major ? a : b));
    y = static_cast<int32_t>(y0 + (x_major ? b : a));
  }

  // The pixels drawn by step k (k >= 0): the corner pixel first when the minor coordinate
  // changes, then pixel k. Returns how many (1 or 2).
  int StepPixels(int64_t k, int32_t (&xs)[2], int32_t (&ys)[2]) const {
    const int64_t m = Minor(k);
    int n = 0;
    if (k > 0 && m != Minor(k - 1)) {
      PixelAt(k - 1, m, xs[0], ys[0]);
      n = 1;
    }
    PixelAt(k, m, xs[n], ys[n]);
    return n + 1;
  }

  // True when m(i) == t, tested without a division: 2 dmaj t <= 2 i dmin + dmaj < 2 dmaj (t+1).
  bool HasMinor(int64_t i, int64_t t) const {
    const int64_t v = 2 * i * dmin + dmaj;
    const int64_t lo = 2 * static_cast<int64_t>(dmaj) * t;
    return lo <= v && v < lo + 2 * static_cast<int64_t>(dmaj);
  }

  // True when the line has drawn pixel (x, y) after drawing major indices [0, drawn).
  bool Occupies(int32_t x, int32_t y, int64_t drawn) const {
    const int64_t pmaj = x_major ? x - x0 : y - y0;
    const int64_t pmin = x_major ? y - y0 : x - x0;
    const int64_t i = pmaj * smaj;
    if (i < 0 || i >= drawn) return false;
    const int64_t t = smin == 0 ? (pmin == 0 ? 0 : -1) : pmin * smin;
    if (t < 0) return false;
    if (HasMinor(i, t)) return true;
    // Corner pixel of step i + 1: major i, minor m(i + 1) != m(i).
    return i + 1 < drawn && HasMinor(i + 1, t);
  }
};

}  // namespace gestalt
