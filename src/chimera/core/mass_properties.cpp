// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/mass_properties.hpp"

#include <Eigen/Geometry>

namespace chimera {

MassProperties mass_properties(const MatrixX3d& V, const MatrixX3i& F) {
  // Each tetrahedron (o, p, q, r) contributes its signed volume p . (q x r) / 6 and that volume
  // times its centroid (o + p + q + r) / 4.
  const Eigen::Vector3d o = V.rows() ? Eigen::Vector3d(V.colwise().mean().transpose()) : Eigen::Vector3d::Zero();
  double six_volume = 0, shifted_volume = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    six_volume += a.dot(b.cross(c));
    const Eigen::Vector3d p = a - o, q = b - o, r = c - o;
    const double v = p.dot(q.cross(r)) / 6.0;
    shifted_volume += v;
    moment += v * (p + q + r) / 4.0;
  }
  MassProperties m;
  m.volume = six_volume / 6.0;
  m.centroid = shifted_volume != 0 ? Eigen::Vector3d(moment / shifted_volume + o) : o;
  return m;
}

double signed_volume(const MatrixX3d& V, const MatrixX3i& F) { return mass_properties(V, F).volume; }

Eigen::Vector3d volume_centroid(const MatrixX3d& V, const MatrixX3i& F) { return mass_properties(V, F).centroid; }

}  // namespace chimera
