// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/bone_segments.hpp"

#include <Eigen/LU>
#include <algorithm>

namespace chimera {

MatrixX3d bind_joint_positions(const Skeleton& s) {
  MatrixX3d P(s.size(), 3);
  for (int j = 0; j < s.size(); ++j) {
    const Eigen::Matrix4d bind = s.joints[j].inverse_bind.inverse();
    P.row(j) = bind.block<3, 1>(0, 3).transpose();
  }
  return P;
}

std::vector<BoneSegment> bone_segments(const Skeleton& s, const MatrixX3d& P, const BoneSegmentOptions& opts) {
  std::vector<std::vector<int>> children(s.size());
  for (int j = 0; j < s.size(); ++j)
    if (s.joints[j].parent >= 0) children[s.joints[j].parent].push_back(j);

  std::vector<BoneSegment> out;
  for (int j = 0; j < s.size(); ++j) {
    const Eigen::Vector3d a = P.row(j).transpose();
    for (int c : children[j]) out.push_back({j, c, a, P.row(c).transpose()});
    if (!children[j].empty()) continue;
    // Zero-length bones are common (a root placed on the hips), so look past them for a direction.
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    for (int p = s.joints[j].parent; p >= 0; p = s.joints[p].parent) {
      dir = P.row(j) - P.row(p);
      if (dir.squaredNorm() > 0) break;
    }
    out.push_back({j, -1, a, a + opts.leaf_fraction * dir});
  }
  return out;
}

Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const BoneSegment& s) {
  const Eigen::Vector3d d = s.b - s.a;
  const double len2 = d.squaredNorm();
  if (!(len2 > 0)) return s.a;
  const double t = std::clamp((p - s.a).dot(d) / len2, 0.0, 1.0);
  return s.a + t * d;
}

double distance_to_segment(const Eigen::Vector3d& p, const BoneSegment& s) {
  return (p - closest_point_on_segment(p, s)).norm();
}

}  // namespace chimera
