// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Clean-up of a freshly bridged seam (paper section 4.1, Figure 2(c)): refine bridge triangles
// whose edges are much longer than the mesh around them, then smooth the seam locally.
#include <array>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct SeamSmoothingOptions {
  // Refinement is a small adaptive remesher restricted to the seam faces, whose target edge length
  // at a point blends geometrically between the local edge lengths of the two loops (the mean
  // length of the untouched mesh edges at the nearest loop vertex on each side). Splitting alone
  // cannot grade a coarse loop down to a fine one (a 10-gon bridged to a 200-gon keeps its fans of
  // 20 needles), so the remesher also collapses and flips edges at the vertices it created, and
  // relaxes them tangentially. The loops' own vertices and faces are never changed by it.
  double split_ratio = 4.0 / 3.0;     // split seam edges longer than this times the target
  double collapse_ratio = 4.0 / 5.0;  // collapse created vertices on edges shorter than this
  int remesh_iterations = 5;
  int max_vertices_per_face = 8;      // bound on created vertices per initial seam face
  // Smoothing moves the seam vertices and this many rings around them; the next ring and the rest
  // of the mesh stay fixed.
  int rings = 2;
  int iterations = 10;
  // Taubin's lambda|mu form of the uniform Laplacian: a shrink step then an inflate step, so the
  // seam is smoothed without shrinking the shape.
  double lambda = 0.5;
  double mu = -0.53;
};

struct SeamRefinement {
  std::vector<int> new_vertices;  // created vertices (numbered after the input's), in order
  // Per new vertex, the nearest loop vertex on each side of the seam and the blend t to apply:
  // attributes such as skin weights interpolate as (1 - t) a + t b.
  std::vector<std::array<int, 2>> anchors;
  std::vector<double> blend;
  int splits = 0, collapses = 0, flips = 0;
};

// Remeshes the seam faces (seam_faces: indices into mesh.F) as described above, keeping a closed
// manifold closed. Faces and created vertices that survive are kept, the rest removed; mesh.F
// is renumbered (faces keep their order) and seam_faces replaced by the new seam. Corner tables
// (UV, normals), colours and materials follow.
SeamRefinement refine_seam(Mesh& mesh, std::vector<int>& seam_faces, const SeamSmoothingOptions& opts = {});

// Taubin-smooths the vertices of the seam faces and opts.rings rings around them in V (#V by 3),
// keeping every other vertex fixed. Returns the vertices it moved.
std::vector<int> smooth_seam(MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& seam_faces,
                             const SeamSmoothingOptions& opts = {});

}  // namespace chimera
