// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/similarity.hpp"

#include <Eigen/Geometry>

#include "chimera/core/model.hpp"

namespace chimera {

void transform_model(RiggedModel& m, double scale, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  for (int v = 0; v < m.mesh.V.rows(); ++v)
    m.mesh.V.row(v) = (scale * R * m.mesh.V.row(v).transpose() + t).transpose();
  for (int n = 0; n < m.mesh.N.rows(); ++n) m.mesh.N.row(n) = (R * m.mesh.N.row(n).transpose()).transpose();

  Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
  A.block<3, 3>(0, 0) = scale * R;
  A.block<3, 1>(0, 3) = t;
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  S.block<3, 3>(0, 0) *= scale;
  const Eigen::Quaterniond q(R);

  // Children: L' = S L S^-1 (translation scaled). Roots: L' = A L S^-1. IB' = S IB A^-1.
  const Eigen::Matrix4d Ainv = A.inverse();
  for (auto& j : m.skeleton.joints) {
    if (j.parent < 0) {
      j.rest.t = scale * R * j.rest.t + t;
      j.rest.r = (q * j.rest.r).normalized();
    } else {
      j.rest.t *= scale;
    }
    j.inverse_bind = S * j.inverse_bind * Ainv;
  }
  std::vector<Clip*> all;
  for (auto& clip : m.clips) all.push_back(&clip);
  for (auto& sc : m.source_clips) all.push_back(&sc.clip);
  for (Clip* clip : all)
    for (auto& ch : clip->channels) {
      const bool root = m.skeleton.joints[ch.joint].parent < 0;
      const bool cubic = ch.translation.interpolation == Interpolation::CubicSpline;
      for (size_t k = 0; k < ch.translation.values.size(); ++k) {
        auto& v = ch.translation.values[k];
        const bool tangent = cubic && k % 3 != 1;  // tangents transform linearly, without t
        v = root ? Eigen::Vector3d(scale * R * v + (tangent ? Eigen::Vector3d::Zero() : t)) : Eigen::Vector3d(scale * v);
      }
      if (root)
        for (auto& r : ch.rotation.values) r = q * r;  // tangents too: left-multiplication is linear
    }
  if (m.meta.symmetry) {
    auto& p = *m.meta.symmetry;
    const Eigen::Vector3d n = R * p.normal;
    const Eigen::Vector3d x0 = scale * R * (p.normal * p.offset) + t;
    p.normal = n;
    p.offset = n.dot(x0);
    p.error *= scale;
  }
  m.meta.metres_per_unit /= scale;
}

}  // namespace chimera
