// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// How far a shape is from mirror symmetric about the canonical plane x = 0.
#include "chimera/core/mesh.hpp"

namespace chimera {

// RMS over the vertices of the distance from each mirrored vertex (x -> -x) to the nearest
// vertex, divided by the bounding-box diagonal. 0 for
// a mesh whose vertex set is mirror symmetric.
double symmetry_residual(const MatrixX3d& V);

}  // namespace chimera
