// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/joint_from_pins.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace chimera {

Result<JointMechanism> joint_from_pins(const Eigen::Vector3d& /*centre*/, const Eigen::Vector3d& bone,
                                       const std::vector<Eigen::Vector3d>& pins, const JointFromPinsOptions& o) {
  if (pins.empty()) return bad_input("", "no pins");
  if (!bone.allFinite() || bone.norm() < 1e-12) return bad_input("", "the bone direction is zero");
  const Eigen::Vector3d b = bone.normalized();
  std::vector<Eigen::Vector3d> d;
  for (const auto& p : pins) {
    if (!p.allFinite() || p.norm() < 1e-12) return bad_input("", "a pin direction is zero or not finite");
    d.push_back(p.normalized());
  }
  const double tol = std::sin(o.plane_tolerance_deg * M_PI / 180.0);

  // The plane through the centre containing the bone that best fits the pins: its normal n is
  // perpendicular to b and minimises sum (n . p)^2, the smallest eigenvector of the pins' scatter
  // projected onto the plane perpendicular to b.
  const Eigen::Vector3d u = b.unitOrthogonal(), v = b.cross(u);
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (const auto& p : d) {
    const Eigen::Vector2d q(p.dot(u), p.dot(v));
    S += q * q.transpose();
  }
  Eigen::Vector3d n;
  if (S.trace() < 1e-18) {
    n = u;  // every pin along the bone: any plane through it
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
    const Eigen::Vector2d e = es.eigenvectors().col(0);  // smallest eigenvalue first
    n = (e.x() * u + e.y() * v).normalized();
  }
  bool planar = true;
  for (const auto& p : d) planar = planar && std::abs(p.dot(n)) <= tol;

  JointMechanism m;
  m.user_set = true;
  if (planar) {
    // Signed angle of each pin from the bone about n; orient n so that the largest swing is positive.
    auto angle = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d q = p - p.dot(n) * n;
      return std::atan2(b.cross(q).dot(n), b.dot(q));
    };
    double lo = 0, hi = 0;
    for (const auto& p : d) {
      const double a = angle(p);
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    if (-lo > hi) {
      n = -n;
      std::swap(lo, hi);
      lo = -lo;
      hi = -hi;
    }
    m.type = JointType::Hinge;
    m.axis = n;
    m.dominance = 0;
    m.max_angle = std::max(-lo, hi);
    m.limits.push_back({n, lo, hi});
  } else {
    double cone = 0;
    for (const auto& p : d) cone = std::max(cone, std::acos(std::clamp(p.dot(b), -1.0, 1.0)));
    m.type = JointType::Ball;
    m.axis = b;
    m.dominance = 1;
    m.max_angle = cone;
    m.limits.push_back({b, 0.0, cone});
  }
  return m;
}

}  // namespace chimera
