// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/geometry.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace chimera {

Box bounding_box(const MatrixX3d& V) {
  Box b;
  if (V.rows() == 0) return b;
  b.min = V.colwise().minCoeff().transpose();
  b.max = V.colwise().maxCoeff().transpose();
  return b;
}

MatrixX3d face_normals(const MatrixX3d& V, const MatrixX3i& F) {
  MatrixX3d N(F.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    N.row(f) = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  }
  return N;
}

MatrixX3d vertex_normals(const MatrixX3d& V, const MatrixX3i& F) {
  MatrixX3d N = MatrixX3d::Zero(V.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 * area: area weighting for free
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (int v = 0; v < N.rows(); ++v) {
    const double len = N.row(v).norm();
    N.row(v) = len > 0 ? Eigen::RowVector3d(N.row(v) / len) : Eigen::RowVector3d(0, 1, 0);
  }
  return N;
}

double surface_area(const MatrixX3d& V, const MatrixX3i& F) {
  double a = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p = V.row(F(f, 0)), q = V.row(F(f, 1)), r = V.row(F(f, 2));
    a += 0.5 * (q - p).cross(r - p).norm();
  }
  return a;
}

const char* UpAxisGuess::name() const {
  static const char* names[2][3] = {{"-X", "-Y", "-Z"}, {"+X", "+Y", "+Z"}};
  return names[sign > 0][axis];
}

UpAxisGuess guess_up_axis(const MatrixX3d& V, const MatrixX3i& F) {
  // A character stands on its lowest points: for each of the six directions, measure the area of
  // faces that lie in the bottom 3% of the extent and face down. Standing characters show feet there.
  UpAxisGuess g;
  if (V.rows() == 0 || F.rows() == 0) return g;
  const Box box = bounding_box(V);
  const MatrixX3d N = face_normals(V, F);
  std::array<double, 6> score{};
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p = V.row(F(f, 0)), q = V.row(F(f, 1)), r = V.row(F(f, 2));
    const double area = 0.5 * (q - p).cross(r - p).norm();
    const Eigen::Vector3d c = (p + q + r) / 3.0;
    for (int axis = 0; axis < 3; ++axis) {
      const double ext = box.size()[axis];
      if (ext <= 0) continue;
      // sign +1 means "up is +axis": the bottom is at min, and contact faces point to -axis.
      if (c[axis] - box.min[axis] < 0.03 * ext && N(f, axis) < -0.5) score[2 * axis + 1] += area;
      if (box.max[axis] - c[axis] < 0.03 * ext && N(f, axis) > 0.5) score[2 * axis] += area;
    }
  }
  int best = 3;  // +Y, the glTF convention, wins ties
  for (int i = 0; i < 6; ++i)
    if (score[i] > score[best] * 1.5) best = i;
  g.axis = best / 2;
  g.sign = best % 2 ? 1 : -1;
  double second = 0;
  for (int i = 0; i < 6; ++i)
    if (i != best) second = std::max(second, score[i]);
  g.confidence = score[best] > 0 ? 1.0 - second / score[best] : 0.0;
  if (g.confidence < 0) g.confidence = 0;
  return g;
}

}  // namespace chimera
