// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The point of a triangle nearest to a query point, with its barycentric coordinates.
// Source: C. Ericson, Real-Time Collision Detection (2005), section 5.1.5: the Voronoi regions of
// the three vertices, then of the three edges, then the face.
#include <Eigen/Core>

namespace chimera {

struct TrianglePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // on the triangle
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // of `point` in (a, b, c): each in [0,1], sum 1
};

// Closest point of triangle (a, b, c) to p. Preconditions: finite inputs. A degenerate triangle
// (three collinear corners) gives a point of one of its edges or, when the face region's
// denominator vanishes, its first corner a.
TrianglePoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const Eigen::Vector3d& c);

}  // namespace chimera
