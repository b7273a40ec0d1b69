// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// How a posed figure comes to rest on a table: tipped about its lowest point, then about its two
// lowest, until at least three points touch (the support of section 5.2).
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct SettleOptions {
  double contact_tolerance = 0.8;  // as BalanceOptions::contact_tolerance
  double max_tilt_deg = 25.0;      // more than this and the pose is not the one designed
  int max_steps = 8;
  // Stop as soon as the contacts span a polygon, wherever the centre of mass is: the pose as
  // designed, resting on its lowest points, which carving then tries to balance (section 5.2).
  bool until_polygon = false;
};

struct Settled {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // apply to every piece's pose
  double tilt_deg = 0.0;                                     // total rotation
  bool ok = true;                                            // false: tipped beyond max_tilt_deg
};

// `points` (#P by 3, +Y up) are the posed figure's vertices, `com` its centre of mass. Until the
// centre of mass is above the contacts (within the tolerance of the lowest point), the figure
// turns about the contact point, contact segment or the support edge the centre of mass is beyond,
// by the smallest angle that brings another point down (a rigid body tipping under gravity). A
// figure on a support polygon that would tip beyond max_tilt_deg is falling rather than settling:
// it is left on that polygon, unbalanced, for the carving. `tilt_deg` sums the tipping angles.
Settled settle_pose(const MatrixX3d& points, const Eigen::Vector3d& com, const SettleOptions& o = {});

}  // namespace chimera
