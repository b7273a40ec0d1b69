// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/mesh_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "chimera/core/closest_point_index.hpp"

namespace chimera {

namespace {
std::vector<Eigen::Vector3d> samples_near(const Mesh& m, const Eigen::Vector3d& c, double r) {
  std::vector<Eigen::Vector3d> s;
  for (int i = 0; i < m.V.rows(); ++i)
    if ((m.V.row(i).transpose() - c).norm() <= r) s.push_back(m.V.row(i).transpose());
  for (int f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), d = m.V.row(m.F(f, 2));
    const Eigen::Vector3d g = (a + b + d) / 3;
    if ((g - c).norm() > r) continue;
    s.push_back(g);
    s.push_back((a + b) / 2);
    s.push_back((b + d) / 2);
    s.push_back((d + a) / 2);
  }
  return s;
}
Mesh faces_near(const Mesh& m, const Eigen::Vector3d& c, double r) {
  std::vector<int> keep;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((m.V.row(m.F(f, k)).transpose() - c).norm() <= r) {
        keep.push_back(f);
        break;
      }
  Mesh out;
  out.V = m.V;
  out.F.resize(keep.size(), 3);
  for (size_t i = 0; i < keep.size(); ++i) out.F.row(i) = m.F.row(keep[i]);
  return out;
}
}  // namespace

double surface_gap(const Mesh& A, const Mesh& B, const Eigen::Vector3d& centre, double radius) {
  double best = std::numeric_limits<double>::infinity();
  // Faces a little beyond the radius so that samples near its edge see their true neighbours.
  const Mesh Bn = faces_near(B, centre, 1.5 * radius), An = faces_near(A, centre, 1.5 * radius);
  const ClosestPointIndex to_B(Bn.V, Bn.F), to_A(An.V, An.F);
  for (const auto& p : samples_near(A, centre, radius)) best = std::min(best, to_B.distance(p));
  for (const auto& p : samples_near(B, centre, radius)) best = std::min(best, to_A.distance(p));
  return best;
}

}  // namespace chimera
