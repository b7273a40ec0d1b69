// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/motion_extent.hpp"

#include <Eigen/Geometry>

namespace chimera {

Eigen::Matrix3d joint_motion(const Joint& j, const Trs& posed) {
  return j.rest.r.normalized().toRotationMatrix().transpose() * posed.r.normalized().toRotationMatrix();
}

// Eq. rho
std::vector<double> motion_extent(const Skeleton& s, const std::vector<Pose>& poses) {
  std::vector<double> rho(s.size(), 0.0);
  for (const Pose& p : poses)
    for (int i = 0; i < s.size() && i < static_cast<int>(p.size()); ++i)
      rho[i] += (joint_motion(s.joints[i], p[i]) - Eigen::Matrix3d::Identity()).squaredNorm();
  return rho;
}

}  // namespace chimera
