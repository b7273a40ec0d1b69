// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The medial graph the skeleton embedding searches (Baran and Popovic 2007, "Automatic rigging
// and animation of 3D characters", section 3.1): the curve skeleton's nodes with the local
// thickness at each, long edges subdivided, and short end branches (bumps, fingers, ears) marked
// as pruned.
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/rig/curve_skeleton.hpp"

namespace chimera {

// The curve skeleton as a weighted graph of candidate joint positions.
struct MedialGraph {
  MatrixX3d P;                          // #N by 3 node positions
  Eigen::VectorXd radius;               // #N local half-thickness of the shape at each node
  std::vector<std::vector<int>> adj;    // #N neighbour lists
  std::vector<bool> pruned;             // #N: on a short spurious branch (bumps, fingers, ears)
  double height = 1.0;                  // the mesh's +Y extent, the length unit of every penalty
  int num_nodes() const { return static_cast<int>(P.rows()); }
  int degree(int i) const { return static_cast<int>(adj[i].size()); }
};

struct MedialGraphOptions {
  double max_edge = 0.02;        // subdivide longer edges (fraction of the height)
  double min_branch = 0.06;      // prune end branches shorter than this (fraction of the height)...
  double min_branch_radius = 1.5;  // ...or than this many times the radius where they join
};

// Builds the graph from the curve skeleton of the mesh V (#V by 3), F (#F by 3): radii from the
// mesh vertices that contracted onto each node, long edges subdivided, short branches marked.
MedialGraph medial_graph(const MatrixX3d& V, const MatrixX3i& F, const CurveSkeleton& cs,
                         const MedialGraphOptions& opts = {});

}  // namespace chimera
