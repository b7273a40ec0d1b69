// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The plane fitted to a boundary loop, and the small shift that opens a gap between two parts
// before they are bridged (paper section 4.1: "shifting one part slightly along the normal of the
// fitting plane of the boundary vertices").
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct BoundaryPlane {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // Unit normal, right-handed about the loop direction. For a loop that runs with its mesh on the
  // left (as boundary_loops returns it) this points into the mesh, away from the opening.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double rms_distance = 0.0;      // RMS distance of the loop vertices to the plane
  double diameter = 0.0;          // largest distance between two loop vertices
  double mean_edge_length = 0.0;  // mean length of the loop's edges
};

// Least-squares plane through the loop vertices V(loop[k]) (V is #V by 3). The normal is the
// eigenvector of the smallest eigenvalue of their covariance, signed to agree with the loop's
// vector area. Loops with fewer than 3 vertices give the default plane through their centroid.
BoundaryPlane fit_boundary_plane(const MatrixX3d& V, const std::vector<int>& loop);

// Translation to apply to a part so that its loop lies at least `gap` in front of the main loop,
// measured along the part's plane normal from the part's centroid to the main's. Zero when the gap
// is already there; never longer than `gap`, so a badly placed part is not silently moved far.
Eigen::Vector3d gap_shift(const BoundaryPlane& part, const BoundaryPlane& main, double gap);

}  // namespace chimera
