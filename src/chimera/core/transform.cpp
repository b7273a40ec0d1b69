// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/transform.hpp"

#include "chimera/core/nearest_rotation.hpp"

namespace chimera {

Eigen::Matrix4d Trs::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = r.normalized().toRotationMatrix() * s.asDiagonal();
  m.block<3, 1>(0, 3) = t;
  return m;
}

Trs Trs::from_matrix(const Eigen::Matrix4d& m) {
  Trs out;
  out.t = m.block<3, 1>(0, 3);
  Eigen::Matrix3d a = m.block<3, 3>(0, 0);
  out.s = Eigen::Vector3d(a.col(0).norm(), a.col(1).norm(), a.col(2).norm());
  if (a.determinant() < 0) out.s.x() = -out.s.x();
  Eigen::Matrix3d rot = a;
  for (int i = 0; i < 3; ++i)
    if (out.s[i] != 0) rot.col(i) /= out.s[i];
  // Re-orthonormalize: accumulated float noise in inputs would otherwise leak into the quaternion.
  out.r = Eigen::Quaterniond(nearest_rotation(rot)).normalized();
  return out;
}

}  // namespace chimera
