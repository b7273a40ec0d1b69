// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The size of a joint's mechanism: a sphere fitted to the vertices the joint dominates (5.1).
#include <Eigen/Core>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skin.hpp"

namespace chimera {

struct SphereFitOptions {
  double weight_threshold = 0.8;  // the paper's omega
};

struct JointSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  int support = 0;       // vertices with weight above the threshold
  bool fitted = false;   // false: too few or degenerate points, centre/radius are the fallback
};

// Weighted algebraic least-squares sphere |x|^2 = 2 c.x + k (r^2 = k + |c|^2), each vertex
// weighted by its skinning weight for `joint`, over the vertices whose weight exceeds the
// threshold. V is #V by 3, W is #V by #J. When fewer than 4 vertices qualify or the fit is
// degenerate (points on a plane or a long tube give a centre far outside them), the centre is
// their weighted mean and the radius their weighted RMS distance to it; with no vertex at all,
// `fallback` and radius 0.
JointSphere fit_joint_sphere(const MatrixX3d& V, const SkinWeights& W, int joint, const Eigen::Vector3d& fallback,
                             const SphereFitOptions& o = {});

}  // namespace chimera
