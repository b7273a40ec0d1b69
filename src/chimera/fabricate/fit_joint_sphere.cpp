// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/fit_joint_sphere.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace chimera {

JointSphere fit_joint_sphere(const MatrixX3d& V, const SkinWeights& W, int joint, const Eigen::Vector3d& fallback,
                             const SphereFitOptions& o) {
  JointSphere s;
  s.centre = fallback;
  std::vector<int> idx;
  std::vector<double> w;
  for (int v = 0; v < W.outerSize() && v < V.rows(); ++v)
    for (SkinWeights::InnerIterator it(W, v); it; ++it)
      if (it.col() == joint && it.value() > o.weight_threshold) {
        idx.push_back(v);
        w.push_back(it.value());
      }
  s.support = static_cast<int>(idx.size());
  if (idx.empty()) return s;
  double wsum = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < idx.size(); ++i) {
    mean += w[i] * V.row(idx[i]).transpose();
    wsum += w[i];
  }
  mean /= wsum;
  double spread = 0;
  for (size_t i = 0; i < idx.size(); ++i) spread += w[i] * (V.row(idx[i]).transpose() - mean).squaredNorm();
  spread = std::sqrt(spread / wsum);
  s.centre = mean;
  s.radius = spread;
  if (idx.size() < 4) return s;
  // Normal equations of sum_i w_i (2 c.x_i + k - |x_i|^2)^2, centred on the mean for conditioning.
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (size_t i = 0; i < idx.size(); ++i) {
    const Eigen::Vector3d x = V.row(idx[i]).transpose() - mean;
    const Eigen::Vector4d a(2 * x.x(), 2 * x.y(), 2 * x.z(), 1.0);
    A += w[i] * a * a.transpose();
    b += w[i] * a * x.squaredNorm();
  }
  const Eigen::Vector4d sol = A.ldlt().solve(b);
  const Eigen::Vector3d c = sol.head<3>();
  const double r2 = sol(3) + c.squaredNorm();
  if (!sol.allFinite() || r2 <= 0 || c.norm() > 2 * spread) return s;
  s.centre = mean + c;
  s.radius = std::sqrt(r2);
  s.fitted = true;
  return s;
}

}  // namespace chimera
