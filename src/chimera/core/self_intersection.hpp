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

// The first pair (face fa of mesh A, face fb of mesh B) that intersects, for two separate meshes
// such as a part and the body before they are joined: every contact counts, and pairs within one
// mesh are never tested. `faces_a` / `faces_b` restrict the faces tested (indices into each F).
std::optional<std::pair<int, int>> first_intersection_between(const Mesh& A, const std::vector<int>& faces_a,
                                                              const Mesh& B, const std::vector<int>& faces_b);

}  // namespace chimera
