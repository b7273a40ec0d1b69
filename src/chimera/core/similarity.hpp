// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Applying a similarity transform (uniform scale, rotation, translation) to a whole rigged model.
#include <Eigen/Core>

namespace chimera {

struct RiggedModel;

// x -> scale * R * x + t for the mesh, and the consistent change of every joint frame, inverse
// bind matrix and animation key, so that posing the result equals transforming the posed input.
// Joint frames stay unscaled: only translations are scaled. R must be a rotation, scale > 0.
void transform_model(RiggedModel& m, double scale, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

}  // namespace chimera
