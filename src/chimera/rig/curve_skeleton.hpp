// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Curve skeleton of a closed mesh by mean-curvature-flow contraction (Tagliasacchi et al. 2012,
// through CGAL), the medial graph that supplies candidate joint positions to embed_skeleton.
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct CurveSkeletonOptions {
  // CGAL's defaults, except max_iterations: the flow converges in 20-60 iterations on the bundled
  // characters, and the cap only bounds the time on a pathological input.
  double max_triangle_angle = 110.0;         // degrees; remeshing splits wider triangles
  double min_edge_length_factor = 0.002;     // edges shorter than this times the bbox diagonal collapse
  double quality_speed_tradeoff = 0.1;       // w_H: larger = smoother, slower contraction
  double medially_centered_speed_tradeoff = 0.2;  // w_M: pull towards the Voronoi poles
  bool medially_centered = true;
  double area_variation_factor = 1e-4;       // stop when the area changes less than this per step
  int max_iterations = 100;
  // Meshes with more faces are decimated to about this many first (0: never); 50k-face meshes
  // otherwise take 5-20 s, and the limbs are still resolved at this size.
  int max_faces = 6000;
};

struct CurveSkeleton {
  MatrixX3d P;                         // #S by 3 skeleton node positions
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> E;  // #E by 2 node pairs (undirected)
  MatrixX3d surface;  // #M by 3 surface points the flow started from (the mesh, decimated)
  std::vector<std::vector<int>> vertices;  // per node: rows of `surface` that contracted onto it
  int num_nodes() const { return static_cast<int>(P.rows()); }
};

// V is #V by 3, F is #F by 3; the mesh must be one closed, oriented 2-manifold component (a
// BadInput error says which of these fails). Every surface point belongs to exactly one node.
Result<CurveSkeleton> curve_skeleton(const MatrixX3d& V, const MatrixX3i& F,
                                     const CurveSkeletonOptions& opts = {});

}  // namespace chimera
