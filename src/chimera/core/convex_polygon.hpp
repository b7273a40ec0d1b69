// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Planar convex polygons: the convex hull of a point set and the signed distance to its boundary
// (the support polygons of standing poses).
// Source: A. M. Andrew, "Another efficient algorithm for convex hulls in two dimensions",
// Information Processing Letters 9(5), 1979 (the monotone chain).
#include <Eigen/Core>
#include <vector>

namespace chimera {

// Vertices of the convex hull of pts, counter-clockwise from the lowest-x (then lowest-y) point;
// collinear and repeated points are dropped. Fewer than three distinct points come back sorted
// and deduplicated (a point or a segment).
std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> pts);

// Distance from p to the boundary of the counter-clockwise convex polygon, positive inside,
// negative outside. A polygon of one or two points has no inside (minus the distance to that point
// or segment); an empty one gives minus infinity.
double signed_distance_to_convex_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p);

}  // namespace chimera
