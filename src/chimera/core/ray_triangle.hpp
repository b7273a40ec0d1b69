// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Where a ray crosses a triangle.
// Source: T. Moller and B. Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection", Journal of
// Graphics Tools 2(1), 1997 (the variant without back-face culling).
#include <Eigen/Core>
#include <optional>

namespace chimera {

struct RayTriangleHit {
  double t = 0.0;  // the hit is o + t d, t > 0
  double u = 0.0;  // barycentrics of the hit: (1 - u - v) a + u b + v c
  double v = 0.0;
};

// The crossing of the ray o + t d (t > 0; d need not be unit, t is in units of |d|) with triangle
// (a, b, c), from either side; none when the ray misses, runs parallel to the triangle's plane
// (|det| < 1e-300) or the triangle is degenerate. Edges and corners count as hits.
std::optional<RayTriangleHit> ray_triangle_intersection(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                        const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                        const Eigen::Vector3d& c);

}  // namespace chimera
