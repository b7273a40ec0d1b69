// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The local remesher behind refine_seam (seam_smoothing.hpp): isotropic remeshing (split long
// edges, collapse short ones, flip towards valence 6, tangential relaxation; Botsch and Kobbelt
// 2004, "A remeshing approach to multiresolution modeling") restricted to the seam faces, with a
// target edge length that blends the two sides' local sizes across the seam.
#include <vector>

#include "chimera/core/growable_mesh.hpp"
#include "chimera/merge/seam_smoothing.hpp"

namespace chimera {

// Remeshes the faces of w listed in seam_faces (indices into w.F), in place: faces outside them
// and the vertices w had are never modified; created vertices may be split off, collapsed and
// moved. On return w's removed faces and vertices are compacted away (created vertices numbered
// after the input's, in out.new_vertices with their anchors), seam_faces lists the seam's faces
// in the new w.F, and the result gives each face of w.F the index it had before compaction
// (an input face keeps its own; faces the remesher made are numbered after the input's).
std::vector<int> remesh_seam_faces(GrowableMesh& w, std::vector<int>& seam_faces, const SeamSmoothingOptions& opts,
                                   SeamRefinement& out);

}  // namespace chimera
