// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The slice of a closed surface by a plane, around one point: the cross-section a joint's
// mechanism has to fit in (pruning rule 3, ball and socket sizing).
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct CrossSection {
  bool found = false;                 // a closed loop of the slice encloses the point
  double area = 0.0;                  // of that loop (model units squared)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double inradius = 0.0;              // distance from the centroid to the loop (0 if outside it)
  std::vector<Eigen::Vector3d> loop;  // the loop's points
};

// Slices (V #V by 3, F #F by 3, closed) by the plane through `point` with normal `normal` and
// returns the smallest loop that encloses the point's projection. Vertices exactly on the plane
// count as above it, so every crossing lies on an edge and loops chain exactly by edge.
CrossSection cross_section(const MatrixX3d& V, const MatrixX3i& F, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& normal);

}  // namespace chimera
