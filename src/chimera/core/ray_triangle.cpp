// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/ray_triangle.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace chimera {

// Moller and Trumbore 1997, section 2 (Cramer's rule on [-d, e1, e2] [t u v]^T = o - a).
std::optional<RayTriangleHit> ray_triangle_intersection(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                        const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                        const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (!(std::abs(det) >= 1e-300)) return std::nullopt;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < 0 || u > 1) return std::nullopt;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0 || u + v > 1) return std::nullopt;
  const double t = e2.dot(qv) * inv;
  if (!(t > 0)) return std::nullopt;
  return RayTriangleHit{t, u, v};
}

}  // namespace chimera
