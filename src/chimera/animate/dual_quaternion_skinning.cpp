// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/dual_quaternion_skinning.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "chimera/core/model.hpp"
#include "chimera/core/nearest_rotation.hpp"
#include "chimera/core/skinning.hpp"

namespace chimera {

namespace {

struct DualQuat {
  Eigen::Vector4d r;  // real part (x, y, z, w)
  Eigen::Vector4d d;  // dual part
};

Eigen::Vector4d mul(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(a[3], a[0], a[1], a[2]) * Eigen::Quaterniond(b[3], b[0], b[1], b[2]);
  return {q.x(), q.y(), q.z(), q.w()};
}

}  // namespace

MatrixX3d dual_quaternion_skinning(const MatrixX3d& V, const SkinWeights& W, const std::vector<Eigen::Matrix4d>& skinning) {
  const int nj = static_cast<int>(skinning.size());
  std::vector<DualQuat> dq(nj);
  std::vector<Eigen::Matrix3d> scale(nj);  // the part of each matrix a rotation cannot hold
  for (int j = 0; j < nj; ++j) {
    const Eigen::Matrix3d A = skinning[j].block<3, 3>(0, 0);
    // Polar decomposition A = R S: R is the rotation the dual quaternion blends.
    const Eigen::Matrix3d R = nearest_rotation(A);
    scale[j] = R.transpose() * A;
    const Eigen::Quaterniond q(R);
    const Eigen::Vector3d t = skinning[j].block<3, 1>(0, 3);
    dq[j].r = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
    dq[j].d = 0.5 * mul(Eigen::Vector4d(t.x(), t.y(), t.z(), 0.0), dq[j].r);
  }
  MatrixX3d out(V.rows(), 3);
  for (int v = 0; v < V.rows(); ++v) {
    int heaviest = -1;
    double wmax = -1;
    for (SkinWeights::InnerIterator it(W, v); it; ++it)
      if (it.value() > wmax) wmax = it.value(), heaviest = static_cast<int>(it.col());
    if (heaviest < 0) {
      out.row(v) = V.row(v);
      continue;
    }
    Eigen::Vector4d br = Eigen::Vector4d::Zero(), bd = Eigen::Vector4d::Zero();
    Eigen::Vector3d scaled = Eigen::Vector3d::Zero();
    const Eigen::Vector3d p = V.row(v).transpose();
    for (SkinWeights::InnerIterator it(W, v); it; ++it) {
      const int j = static_cast<int>(it.col());
      // Antipodal quaternions are the same rotation; blending them must not cancel.
      const double s = dq[j].r.dot(dq[heaviest].r) < 0 ? -it.value() : it.value();
      br += s * dq[j].r;
      bd += s * dq[j].d;
      scaled += it.value() * (scale[j] * p);
    }
    const double n = br.norm();
    if (!(n > 1e-12)) {
      out.row(v) = V.row(v);
      continue;
    }
    br /= n;
    bd /= n;
    const Eigen::Quaterniond q(br[3], br[0], br[1], br[2]);
    // t = 2 d r*
    const Eigen::Vector4d tq = 2.0 * mul(bd, Eigen::Vector4d(-br[0], -br[1], -br[2], br[3]));
    out.row(v) = (q * scaled + tq.head<3>()).transpose();
  }
  return out;
}

MatrixX3d pose_vertices(const RiggedModel& m, const std::vector<Trs>& local, SkinningMethod method) {
  if (method == SkinningMethod::Linear) return pose_vertices(m, local);
  return dual_quaternion_skinning(m.mesh.V, m.weights, skinning_matrices(m.skeleton, local));
}

}  // namespace chimera
