// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Self-intersection test of a triangle mesh (CGAL Polygon Mesh Processing, exact predicates).
#include <utility>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

// Pairs of faces that intersect other than along shared edges or vertices; stops after `limit`
// pairs (0: no limit). Works on any triangle soup, closed or not.
std::vector<std::pair<int, int>> self_intersecting_faces(const MatrixX3d& V, const MatrixX3i& F, int limit = 0);

}  // namespace chimera
