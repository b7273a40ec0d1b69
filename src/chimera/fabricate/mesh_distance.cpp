// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/mesh_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace chimera {

// Ericson, Real-Time Collision Detection, 5.1.5 (closest point on a triangle).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double den = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

double point_mesh_distance(const Eigen::Vector3d& p, const MatrixX3d& V, const MatrixX3i& F, double reach) {
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    if (reach > 0 && (a - p).norm() > reach && (b - p).norm() > reach && (c - p).norm() > reach) continue;
    best = std::min(best, point_triangle_distance(p, a, b, c));
  }
  return best;
}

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
  for (const auto& p : samples_near(A, centre, radius)) best = std::min(best, point_mesh_distance(p, Bn.V, Bn.F));
  for (const auto& p : samples_near(B, centre, radius)) best = std::min(best, point_mesh_distance(p, An.V, An.F));
  return best;
}

}  // namespace chimera
