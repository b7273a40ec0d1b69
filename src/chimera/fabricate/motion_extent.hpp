// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// How much each joint moves over a set of poses (paper section 5.1).
#include <Eigen/Core>
#include <vector>

#include "chimera/core/skeleton.hpp"
#include "chimera/core/transform.hpp"

namespace chimera {

// One pose: the local transform of every joint (#J of them), as sample_clip returns.
using Pose = std::vector<Trs>;

// M_k^i of Eq. 4: joint i's local rotation in pose k relative to its rest local rotation (3 by 3).
// The translation part is left out: it carries model units (rho would change with the print
// height) and a joint's articulation is its rotation.
Eigen::Matrix3d joint_motion(const Joint& j, const Trs& posed);

// paper §5.1 Eq. 4: rho_i = sum_k ||M_k^i - I||_F^2, one value per joint. For a rotation by
// angle t, ||M - I||_F^2 = 4 (1 - cos t).
std::vector<double> motion_extent(const Skeleton& s, const std::vector<Pose>& poses);

}  // namespace chimera
