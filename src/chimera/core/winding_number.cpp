// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/winding_number.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace chimera {

// Jacobson et al. 2013, Eq. 3; tan(Omega / 2) by Van Oosterom and Strackee.
double winding_number(const MatrixX3d& V, const MatrixX3i& F, const Eigen::Vector3d& p) {
  double total = 0.0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose() - p;
    const Eigen::Vector3d b = V.row(F(f, 1)).transpose() - p;
    const Eigen::Vector3d c = V.row(F(f, 2)).transpose() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * M_PI);
}

}  // namespace chimera
