// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Narrowing a wide gap before bridging (ours; the paper bridges the loops as placed). Placement
// matches the loops' centroids, normals and diameters, but not their shapes: the elephant's
// slanted oval neck against the man's waist leaves corresponding points 9 edge lengths apart, and
// a band that wide bridges into slivers that refinement cannot fix without folding. So the part's
// loop is moved onto the main loop (a gap in front of it) and the move fades out over the part's
// surface with geodesic distance from the loop.
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct LoopWarpOptions {
  // surface_merge warps only when the unwarped seam failed or has an angle below this (degrees),
  // and keeps the warped one only if it is better (better_seam).
  double below_min_angle = 5.0;
  // Warp only when some part loop vertex is farther than this many mean edge lengths (of the two
  // loops) from its corresponding point; below it the bridge handles the gap well.
  double min_band = 3.0;
  // The move fades to zero at this many times the largest loop displacement, geodesically from
  // the loop: the surface's slope changes by at most about 1/falloff.
  double falloff = 3.0;
  int smoothing_iterations = 10;  // Jacobi passes over the fading displacement field
};

struct LoopWarp {
  bool applied = false;
  double max_band = 0.0;  // largest loop-to-loop distance before, in mean edge lengths
  double max_displacement = 0.0;
  std::vector<int> moved;          // vertices of the part mesh that moved
  MatrixX3d displacement;          // #moved by 3
};

// The cyclic correspondence between part loop Q and main loop P (both #k by 3 point lists, each
// running with its own mesh on the left, so facing each other they run opposite ways): for every
// vertex of Q, the point of P at the same fraction of arc length, after the rotation of the start
// that minimizes the summed squared distances. #Q by 3.
MatrixX3d corresponding_points(const MatrixX3d& Q, const MatrixX3d& P);

// The warp of mesh (V, F) (#V by 3, #F by 3) that moves each vertex of `loop` to its corresponding
// point on main_points (#P by 3) plus `offset`, fading with geodesic distance from the loop. Does
// nothing (applied = false) when the band is already narrower than opts.min_band.
LoopWarp warp_loop(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& loop, const MatrixX3d& main_points,
                   const Eigen::Vector3d& offset, double mean_edge_length, const LoopWarpOptions& opts = {});

}  // namespace chimera
