// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The rotation nearest to a 3 by 3 matrix: the orthogonal factor R of its polar decomposition
// A = R S, restricted to det R = +1.
// Source: K. Shoemake and T. Duff, "Matrix Animation and Polar Decomposition", Graphics Interface
// 1992; computed from the SVD A = U Sigma V^T as R = U diag(1, 1, det(U V^T)) V^T, the minimizer of
// |A - R|_F over rotations (the orthogonal Procrustes problem; Kabsch 1976).
#include <Eigen/Core>

namespace chimera {

// A is any 3 by 3 matrix (finite); for a reflection or a singular A the smallest singular
// direction is flipped, so the result is always a proper rotation.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& A);

}  // namespace chimera
