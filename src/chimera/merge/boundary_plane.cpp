// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/boundary_plane.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace chimera {

BoundaryPlane fit_boundary_plane(const MatrixX3d& V, const std::vector<int>& loop) {
  BoundaryPlane p;
  const int k = static_cast<int>(loop.size());
  if (k == 0) return p;
  for (int v : loop) p.centroid += V.row(v).transpose();
  p.centroid /= k;
  if (k < 3) return p;

  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d area = Eigen::Vector3d::Zero();
  double perimeter = 0;
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector3d a = V.row(loop[i]).transpose() - p.centroid;
    const Eigen::Vector3d b = V.row(loop[(i + 1) % k]).transpose() - p.centroid;
    cov += a * a.transpose();
    area += a.cross(b);
    perimeter += (b - a).norm();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);  // eigenvalues are sorted ascending
  // A flat loop has a well-defined vector area; its sign carries the loop's sense of rotation.
  if (n.dot(area) < 0) n = -n;
  p.normal = n.normalized();
  p.rms_distance = std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / k);
  p.mean_edge_length = perimeter / k;
  double d2 = 0;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) d2 = std::max(d2, (V.row(loop[i]) - V.row(loop[j])).squaredNorm());
  p.diameter = std::sqrt(d2);
  return p;
}

Eigen::Vector3d gap_shift(const BoundaryPlane& part, const BoundaryPlane& main, double gap) {
  if (!(gap > 0)) return Eigen::Vector3d::Zero();
  // The part's opening faces -normal; the main loop should be at least `gap` beyond it that way.
  const double separation = (main.centroid - part.centroid).dot(-part.normal);
  const double shift = std::clamp(gap - separation, 0.0, gap);
  return shift * part.normal;
}

}  // namespace chimera
