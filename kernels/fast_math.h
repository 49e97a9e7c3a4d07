// Small numeric helpers the hot loops share.
#pragma once

#include <cmath>

namespace gestalt {

// sqrt(x^2 + y^2) without std::hypot's care for overflow and underflow, which pixel
// coordinates, lengths and normalised conic terms never come near. glibc's hypot took 6 % of a
// 5 ms playground-seq frame (perf; docs/RESULTS.md, "Cheaper low level").
inline double Hypot(double x, double y) { return std::sqrt(x * x + y * y); }
inline float Hypot(float x, float y) { return std::sqrt(x * x + y * y); }

}  // namespace gestalt
