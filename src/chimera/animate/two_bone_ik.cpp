// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/two_bone_ik.hpp"

#include <algorithm>
#include <cmath>

#include "chimera/animate/pose_clip.hpp"

namespace chimera {

Eigen::Vector3d two_bone_knee(const Eigen::Vector3d& H, const Eigen::Vector3d& T, double a, double b,
                              const Eigen::Vector3d& pole) {
  Eigen::Vector3d u = T - H;
  double d = u.norm();
  if (d < 1e-12) u = Eigen::Vector3d::UnitY() * -1.0, d = 1e-12;
  u /= d;
  d = std::clamp(d, std::abs(a - b) + 1e-9, a + b - 1e-9);
  const double cos_a = std::clamp((a * a + d * d - b * b) / (2 * a * d), -1.0, 1.0);
  Eigen::Vector3d v = pole - pole.dot(u) * u;
  if (v.norm() < 1e-9) v = Eigen::Vector3d::UnitZ() - u.z() * u;
  if (v.norm() < 1e-9) v = Eigen::Vector3d::UnitX().cross(u);
  v.normalize();
  return H + a * (cos_a * u + std::sqrt(1 - cos_a * cos_a) * v);
}

void reach_two_bones(const Skeleton& s, std::vector<Trs>& local, int hip, int knee, int foot, const Eigen::Vector3d& target,
                     const Eigen::Vector3d& straight_pole) {
  auto pos = [](const Eigen::Matrix4d& G) -> Eigen::Vector3d { return G.block<3, 1>(0, 3); };
  std::vector<Eigen::Matrix4d> G = global_transforms(s, local);
  const Eigen::Vector3d H = pos(G[hip]), K = pos(G[knee]), F = pos(G[foot]);
  const double a = (K - H).norm(), b = (F - K).norm();
  const Eigen::Vector3d line = (F - H).normalized();
  Eigen::Vector3d pole = (K - H) - (K - H).dot(line) * line;
  if (pole.norm() < 0.02 * a) pole = straight_pole;
  const Eigen::Vector3d K2 = two_bone_knee(H, target, a, b, pole.normalized());
  rotate_in_model_space(s, G, hip, Eigen::Quaterniond::FromTwoVectors(K - H, K2 - H), local);
  G = global_transforms(s, local);
  const Eigen::Vector3d K3 = pos(G[knee]), F3 = pos(G[foot]);
  rotate_in_model_space(s, G, knee, Eigen::Quaterniond::FromTwoVectors(F3 - K3, target - K3), local);
}

}  // namespace chimera
