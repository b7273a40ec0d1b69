// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Generalized winding number of a triangle mesh around a point.
// Source: A. Jacobson, L. Kavan, O. Sorkine-Hornung, "Robust Inside-Outside Segmentation using
// Generalized Winding Numbers", SIGGRAPH 2013, Eq. 3 (the sum of the triangles' signed solid
// angles over 4 pi), each solid angle by Van Oosterom and Strackee's formula (1983).
#include <Eigen/Core>

#include "chimera/core/mesh.hpp"

namespace chimera {

// V is #V by 3, F is #F by 3. For a closed, outward-oriented mesh: 1 inside, 0 outside (an
// integer off the surface); for an open one a smooth value in between. Cost O(#F).
double winding_number(const MatrixX3d& V, const MatrixX3i& F, const Eigen::Vector3d& p);

}  // namespace chimera
