#pragma once
// The small numbers of the sphere every module shares: π, and a chord's angle.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace sphmap {

inline constexpr double kPi = std::numbers::pi;

/// The angle (radians) between two unit vectors a chord c = |a − b| apart. Below 0.1 the chord
/// itself (off by c³/24, under 4.2e-5 of it): the footprint extents that use it need no more.
inline double chordToAngle(double c) { return c < 0.1 ? c : 2.0 * std::asin(std::min(1.0, 0.5 * c)); }

} // namespace sphmap
