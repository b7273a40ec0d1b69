// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/skinning.hpp"

#include "chimera/core/model.hpp"
#include "chimera/core/skeleton.hpp"

namespace chimera {

std::vector<Eigen::Matrix4d> skinning_matrices(const Skeleton& s, const std::vector<Trs>& local) {
  auto g = global_transforms(s, local);
  for (int j = 0; j < s.size(); ++j) g[j] = g[j] * s.joints[j].inverse_bind;
  return g;
}

MatrixX3d linear_blend_skinning(const MatrixX3d& V, const SkinWeights& W,
                                const std::vector<Eigen::Matrix4d>& skinning) {
  MatrixX3d out(V.rows(), 3);
  for (int v = 0; v < V.rows(); ++v) {
    Eigen::Matrix<double, 3, 4> blend = Eigen::Matrix<double, 3, 4>::Zero();
    double sum = 0;
    for (SkinWeights::InnerIterator it(W, v); it; ++it) {
      blend += it.value() * skinning[it.col()].topRows<3>();
      sum += it.value();
    }
    if (sum == 0) {
      out.row(v) = V.row(v);
      continue;
    }
    out.row(v) = (blend * V.row(v).transpose().homogeneous()).transpose();
  }
  return out;
}

MatrixX3d pose_vertices(const RiggedModel& m, const std::vector<Trs>& local) {
  if (!m.rigged()) return m.mesh.V;
  return linear_blend_skinning(m.mesh.V, m.weights, skinning_matrices(m.skeleton, local));
}

}  // namespace chimera
