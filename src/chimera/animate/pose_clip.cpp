// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/pose_clip.hpp"

#include <algorithm>
#include <cmath>

namespace chimera {

Eigen::Quaterniond rotation_of(const Eigen::Matrix4d& G) {
  Eigen::Matrix3d A = G.block<3, 3>(0, 0);
  for (int c = 0; c < 3; ++c) {
    const double n = A.col(c).norm();
    if (n > 0) A.col(c) /= n;
  }
  return Eigen::Quaterniond(A).normalized();
}

void rotate_in_model_space(const Skeleton& s, const std::vector<Eigen::Matrix4d>& G, int j, const Eigen::Quaterniond& delta,
                           std::vector<Trs>& local) {
  const int p = s.joints[j].parent;
  const Eigen::Quaterniond P = p >= 0 ? rotation_of(G[p]) : Eigen::Quaterniond::Identity();
  local[j].r = (P.conjugate() * delta * P * local[j].r).normalized();
}

std::vector<double> frame_times(double duration, double fps) {
  const int n = std::max(2, static_cast<int>(std::ceil(duration * fps - 1e-9)) + 1);
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = duration * i / (n - 1);
  return t;
}

Clip clip_from_poses(const Skeleton& s, const std::string& name, const std::vector<double>& times,
                     const std::vector<std::vector<Trs>>& poses) {
  Clip c;
  c.name = name;
  const int nj = s.size();
  const double eps = 1e-9;
  for (int j = 0; j < nj; ++j) {
    const Trs& rest = s.joints[j].rest;
    bool dt = false, dr = false, ds = false;
    for (const auto& pose : poses) {
      dt = dt || (pose[j].t - rest.t).norm() > eps;
      dr = dr || std::abs(std::abs(pose[j].r.dot(rest.r)) - 1.0) > eps;
      ds = ds || (pose[j].s - rest.s).norm() > eps;
    }
    if (!dt && !dr && !ds) continue;
    JointAnimation a;
    a.joint = j;
    for (size_t f = 0; f < poses.size(); ++f) {
      if (dt) a.translation.times.push_back(times[f]), a.translation.values.push_back(poses[f][j].t);
      if (ds) a.scale.times.push_back(times[f]), a.scale.values.push_back(poses[f][j].s);
      if (dr) {
        Eigen::Quaterniond q = poses[f][j].r.normalized();
        if (!a.rotation.values.empty() && q.dot(a.rotation.values.back()) < 0) q.coeffs() *= -1;
        a.rotation.times.push_back(times[f]);
        a.rotation.values.push_back(q);
      }
    }
    c.channels.push_back(std::move(a));
  }
  return c;
}

}  // namespace chimera
