// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Self-intersection test of a triangle mesh (CGAL Polygon Mesh Processing, exact predicates).
#include <optional>
#include <utility>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

// Pairs of faces that intersect other than along shared edges or vertices; stops after `limit`
// pairs (0: no limit). Works on any triangle soup, closed or not.
std::vector<std::pair<int, int>> self_intersecting_faces(const MatrixX3d& V, const MatrixX3i& F, int limit = 0);

// The same restricted to pairs with at least one face in `faces` (indices into F): after an edit
// of a mesh known not to intersect itself, only the edited faces need testing, at a fraction of
// the cost of the whole test.
std::vector<std::pair<int, int>> self_intersecting_faces(const MatrixX3d& V, const MatrixX3i& F,
                                                         const std::vector<int>& faces, int limit = 0);

// The first pair (a face of `a`, a face of `b`; indices into F) that intersects, for two sets of
// faces that share no vertex, such as two meshes before they are joined: every contact counts,
// and pairs within one set are never tested. Empty when none do.
std::optional<std::pair<int, int>> first_intersection_between(const MatrixX3d& V, const MatrixX3i& F,
                                                              const std::vector<int>& a, const std::vector<int>& b);

}  // namespace chimera
