// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Ball-and-socket or hinge, from how a joint turns over the poses (paper section 5.3).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace chimera {

enum class JointType { Ball, Hinge };
const char* to_string(JointType t);
std::optional<JointType> parse_joint_type(const std::string& s);

// A rotation constraint about one axis (model rest frame), the form the studio's pins take: the
// pins give the directions the part may leave the main shape in, which become these limits.
struct RotationLimit {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double min_angle = 0.0;  // radians
  double max_angle = 0.0;
};

struct JointMechanism {
  JointType type = JointType::Ball;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // hinge axis (unit, rest model frame)
  double dominance = 0.0;  // sigma_2 / sigma_1 of the rotation vectors; 0: a single axis
  double max_angle = 0.0;  // largest rotation seen, radians
  bool user_set = false;   // --joint NAME=TYPE
  std::vector<RotationLimit> limits;  // about the principal axes, from the poses (or pins later)
};

struct JointTypeOptions {
  // A hinge when the second principal rotation is below this fraction of the first. Ours: a knee
  // in a walk turns ~15x more about its axis than about any other, a shoulder less than 3x.
  double hinge_ratio = 0.25;
};

// `rotations` are the joint's rotations relative to its parent piece, one per pose, in the rest
// model frame. Their rotation vectors (axis times angle) are analysed by SVD: a dominant first
// singular direction makes a hinge about it; anything else (or no motion) a ball.
JointMechanism estimate_joint_type(const std::vector<Eigen::Matrix3d>& rotations, const JointTypeOptions& o = {});

}  // namespace chimera
