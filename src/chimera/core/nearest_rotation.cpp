// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/nearest_rotation.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

namespace chimera {

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& A) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;  // Eigen orders singular values decreasingly: column 2 is the smallest
    R = U * svd.matrixV().transpose();
  }
  return R;
}

}  // namespace chimera
