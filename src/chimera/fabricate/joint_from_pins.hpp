// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The joint type from the user's pins (paper section 5.3, Figure 9): "the user manipulates the
// pins that denote the directions under which the part shape leaves the main shape. Once the pins
// are set, the joint type can be automatically calculated."
#include <Eigen/Core>
#include <vector>

#include "chimera/core/status.hpp"
#include "chimera/fabricate/estimate_joint_type.hpp"

namespace chimera {

struct JointFromPinsOptions {
  // Ours: a direction within 10 degrees of the plane still counts as in it. A hand-dragged pin
  // misses the plane it was meant for by a few degrees; a pin 15 degrees out of the plane is a
  // deliberate sideways swing, which a hinge could not make.
  double plane_tolerance_deg = 10.0;
};

// centre: the joint's centre (model rest frame; kept for the caller's frame, the rule is about
// directions only). bone: the rest direction the part leaves the main shape in (need not be unit).
// pins: the other directions the part may leave in (each normalized here; at least one).
//
// When the bone and every pin lie within the tolerance in one plane through the centre, a hinge:
// axis = that plane's normal (oriented so the pins turn positively from the bone), limits = one
// RotationLimit about the axis spanning the pins' signed angles from the bone (and 0, the rest).
// Otherwise a ball: one RotationLimit whose axis is the bone and whose max_angle is the cone's
// half-angle (the largest angle of a pin from the bone), min_angle 0.
// BadInput when there are no pins or a pin / the bone is zero or not finite.
Result<JointMechanism> joint_from_pins(const Eigen::Vector3d& centre, const Eigen::Vector3d& bone,
                                       const std::vector<Eigen::Vector3d>& pins,
                                       const JointFromPinsOptions& o = {});

}  // namespace chimera
