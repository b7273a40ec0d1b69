// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Exact point-to-triangle distances, for measuring clearances and walls of the printed pieces.
#include <Eigen/Core>

#include "chimera/core/mesh.hpp"

namespace chimera {

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);
// Distance from p to the nearest face of (V, F); faces with a vertex farther than `reach` from p
// are skipped when reach > 0 (infinity when none is left).
double point_mesh_distance(const Eigen::Vector3d& p, const MatrixX3d& V, const MatrixX3i& F, double reach = 0);

// Smallest distance between the surfaces of A and B near `centre` (within `radius`): every vertex,
// edge midpoint and face centroid of each side against the other's faces. Between a tessellated
// ball and its socket the minimum is reached at a vertex of one and a face of the other, which
// this covers; elsewhere it is an upper bound within half an edge length.
double surface_gap(const Mesh& A, const Mesh& B, const Eigen::Vector3d& centre, double radius);

}  // namespace chimera
