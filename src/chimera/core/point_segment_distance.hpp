// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Distance from a point to a line segment, in any dimension (Ericson 2005, Real-Time Collision
// Detection, 5.1.2): the point's projection onto the segment's line, clamped to the segment.
#include <Eigen/Core>
#include <algorithm>
#include <type_traits>

namespace chimera {

// p, a, b: points of one fixed dimension (Eigen vectors, e.g. Vector2d or Vector3d; a and b may be
// expressions, converted to p's type); the segment runs from a to b. A degenerate segment (a == b)
// gives the distance to a.
template <class Vec>
double point_segment_distance(const Vec& p, const std::type_identity_t<Vec>& a, const std::type_identity_t<Vec>& b) {
  const Vec ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace chimera
