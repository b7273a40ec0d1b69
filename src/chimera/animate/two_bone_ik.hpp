// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Analytic two-bone inverse kinematics (hip -> knee -> foot), the leg solver of the procedural
// gaits and of the foot planting after BVH retargeting.
#include <Eigen/Geometry>
#include <vector>

#include "chimera/core/skeleton.hpp"

namespace chimera {

// Knee position of a two-bone chain hip -> knee -> foot (bone lengths a, b) reaching target T,
// bending in the plane of `pole` (a direction from the hip-target line towards the knee). A target
// out of reach is met as near as the bones allow.
Eigen::Vector3d two_bone_knee(const Eigen::Vector3d& H, const Eigen::Vector3d& T, double a, double b,
                              const Eigen::Vector3d& pole);

// Turns hip and knee (local rotations in `local`) so that the foot joint reaches `target` in model
// space, the knee bending the way it is bent in the current pose (`straight_pole` when the leg is
// straight, within 2% of the thigh's length). Joints below the knee keep their local rotations.
void reach_two_bones(const Skeleton& s, std::vector<Trs>& local, int hip, int knee, int foot, const Eigen::Vector3d& target,
                     const Eigen::Vector3d& straight_pole);

}  // namespace chimera
