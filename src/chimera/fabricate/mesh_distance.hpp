// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The gap between two printed surfaces near a joint, for measuring its clearance (point-to-mesh
// distances are ClosestPointIndex queries, core/closest_point_index.hpp).
#include <Eigen/Core>

#include "chimera/core/mesh.hpp"

namespace chimera {

// Smallest distance between the surfaces of A and B near `centre` (within `radius`): every vertex,
// edge midpoint and face centroid of each side against the other's faces. Between a tessellated
// ball and its socket the minimum is reached at a vertex of one and a face of the other, which
// this covers; elsewhere it is an upper bound within half an edge length.
double surface_gap(const Mesh& A, const Mesh& B, const Eigen::Vector3d& centre, double radius);

}  // namespace chimera
