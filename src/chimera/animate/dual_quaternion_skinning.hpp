// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Dual-quaternion skinning (Kavan et al. 2007), the option next to core's linear blend skinning for
// twist-heavy joints: blending rigid transforms as unit dual quaternions keeps the volume that
// LBS loses where a bone twists (the "candy wrapper").
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/transform.hpp"

namespace chimera {

struct RiggedModel;

// v' = DQ(sum_j w_ij q_j) v with q_j the dual quaternion of skinning[j]'s rigid part and each q_j
// flipped into the hemisphere of the vertex's heaviest joint. V is #V by 3, W is #V by #J. The scale
// of a skinning matrix is applied before the blend (per joint, linearly), so uniform scale works.
MatrixX3d dual_quaternion_skinning(const MatrixX3d& V, const SkinWeights& W,
                                   const std::vector<Eigen::Matrix4d>& skinning);

enum class SkinningMethod { Linear, DualQuaternion };

// The model's vertices in the local pose with either method (Linear is core's pose_vertices).
MatrixX3d pose_vertices(const RiggedModel& m, const std::vector<Trs>& local, SkinningMethod method);

}  // namespace chimera
