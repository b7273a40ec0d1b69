// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/estimate_joint_type.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace chimera {

const char* to_string(JointType t) { return t == JointType::Hinge ? "hinge" : "ball"; }

std::optional<JointType> parse_joint_type(const std::string& s) {
  if (s == "ball") return JointType::Ball;
  if (s == "hinge") return JointType::Hinge;
  return std::nullopt;
}

JointMechanism estimate_joint_type(const std::vector<Eigen::Matrix3d>& rotations, const JointTypeOptions& o) {
  JointMechanism m;
  if (rotations.empty()) return m;
  Eigen::MatrixXd W(3, rotations.size());
  for (size_t k = 0; k < rotations.size(); ++k) {
    const Eigen::AngleAxisd aa(rotations[k]);
    W.col(k) = aa.axis() * aa.angle();
    m.max_angle = std::max(m.max_angle, std::abs(aa.angle()));
  }
  if (m.max_angle < 1e-6) return m;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(W, Eigen::ComputeFullU);
  const Eigen::Vector3d sv = svd.singularValues().head<3>().eval();
  m.dominance = sv(0) > 0 ? sv(1) / sv(0) : 0.0;
  m.axis = svd.matrixU().col(0).normalized();
  for (int a = 0; a < 3; ++a) {
    RotationLimit l;
    l.axis = svd.matrixU().col(a);
    for (int k = 0; k < W.cols(); ++k) {
      const double t = W.col(k).dot(l.axis);
      l.min_angle = std::min(l.min_angle, t);
      l.max_angle = std::max(l.max_angle, t);
    }
    m.limits.push_back(l);
  }
  m.type = m.dominance < o.hinge_ratio ? JointType::Hinge : JointType::Ball;
  return m;
}

}  // namespace chimera
