// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Multi-pose balancing by carving the torso piece's interior (paper section 5.2, Figure 7).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

// Lengths in the pieces' units (mm at print scale); +Y is up (gravity along -Y).
struct BalanceOptions {
  double voxel = 0.0;           // voxel edge; 0: the torso's longest side / 48
  double min_wall = 1.6;        // material kept between any void and any surface of the torso
  double contact_tolerance = 0.8;  // points this close to the ground touch it (a 0.2-0.3 mm FDM
                                   // layer, elephant's foot and bed levelling are below it)
  double min_margin = 1.0;      // every pose must reach this margin (mm) to count as standing
  double batch_fraction = 0.02; // voxels carved between centre-of-mass updates, of the candidates
  double carve_min_fraction = 0.1;  // besides the torso, pieces with at least this fraction of the
                                    // volume are carved too (ours; < 0: the torso only, as the paper)
};

// A pose of the articulated print: each piece's rigid transform (4 by 4, rest -> posed). The
// result is then dropped onto the ground (lowest point at y = 0) before anything is measured.
using PiecePose = std::vector<Eigen::Matrix4d>;

struct PoseBalance {
  std::vector<Eigen::Vector2d> support;   // convex support polygon, (x, z) counter-clockwise
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // c*_k: the point of largest margin
  double target_margin = 0.0;
  Eigen::Vector3d com_before = Eigen::Vector3d::Zero(), com_after = Eigen::Vector3d::Zero();
  double margin_before = 0.0, margin_after = 0.0;  // signed distance of the projected COM to the
                                                   // polygon's boundary, positive inside
  double ground_shift = 0.0;                       // added to y to rest on the ground
};

struct CarvedVoxel {
  int piece = 0;
  Eigen::Vector3i index = Eigen::Vector3i::Zero();  // in the grid of the piece's rest pose
};

struct BalanceResult {
  std::vector<PoseBalance> poses;
  std::vector<CarvedVoxel> carved;
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();  // the torso's grid
  double voxel = 0.0;
  double carved_volume = 0.0;
  std::vector<Mesh> voids;               // per piece, closed, outward: its carved region (empty if none)
  std::vector<int> failing;              // poses that stay below min_margin
  int candidates = 0;                    // voxels deep enough inside to be carvable
};


// paper §5.2 Eq. 5: argmin sum_k ||(c(S_k, I_k) - c*_k)^perp-g||^2, by the paper's carving
// heuristic in the order of Eq. 6 (d_i). pieces[0] is the torso, always carvable; others too when
// heavy (carve_min_fraction). Voxels of each carvable piece at rest, deeper than min_wall, are
// carried rigidly by the piece's transform into every pose; they are carved until every pose
// reaches min_margin or no candidate is left (then the best state seen is kept and `failing`
// names the poses). Each piece's carved set is kept well-composed so that its voxel boundary is a
// closed 2-manifold.
Result<BalanceResult> balance_poses(const std::vector<Mesh>& pieces, const std::vector<PiecePose>& poses,
                                    const BalanceOptions& o = {});

}  // namespace chimera
