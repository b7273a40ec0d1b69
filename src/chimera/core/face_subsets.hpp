// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Subsets of a triangle mesh's faces: the rows listed, a compact copy of them, and the faces of
// each vertex-connected component.
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

// The rows of F (#F by 3) whose indices are listed, in that order, on the same vertices.
MatrixX3i select_faces(const MatrixX3i& F, const std::vector<int>& faces);

// The listed faces as a mesh of their own: V_out holds only the vertices they use (in order of
// first use by the faces), F_out indexes it. Indices into F must be valid (precondition).
struct FaceSubset {
  MatrixX3d V;  // #Vs by 3
  MatrixX3i F;  // #faces by 3
};
FaceSubset compact_faces(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces);

// The faces of each vertex-connected component (core/topology.hpp's connected_components), each
// list ascending; components numbered as there.
std::vector<std::vector<int>> component_faces(const MatrixX3i& F, int num_vertices);

}  // namespace chimera
