// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Translation-rotation-scale transforms, the form glTF nodes and animation channels use.
#include <Eigen/Geometry>

namespace chimera {

struct Trs {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d s = Eigen::Vector3d::Ones();

  // T * R * S as a 4 by 4 matrix.
  Eigen::Matrix4d matrix() const;
  // Decomposes an affine matrix into T, R, S (positive scale; a reflection is folded into R's sign
  // by negating one scale axis).
  static Trs from_matrix(const Eigen::Matrix4d& m);
};

}  // namespace chimera
