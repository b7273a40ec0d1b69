// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Retargeting BVH motion capture onto any skeleton with humanoid labels (or the humanoid upper body
// of a centaur), by label: BVH joint names map to (label, role in the limb) through a table of the
// usual CMU names, and every mapped target bone copies the model-space direction change of its BVH
// bone. That handles different bone lengths (directions, not offsets, are copied; the root's path
// is scaled by the leg-length ratio), different rest poses (each bone gets a rest-offset rotation
// aligning the BVH rest direction to the target's) and rotation orders (io composes the BVH
// channels in their listed order before this sees them). The capture's root path drives the root
// of the target's leg subtree (the pelvis), so the whole body travels; stance feet are then held
// in place by two-bone IK (plant_feet).
#include <string>
#include <utility>
#include <vector>

#include "chimera/animate/plant_feet.hpp"
#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

enum class RetargetScope {
  Auto,       // Full when the target has biped legs (leg.L/leg.R), else UpperBody
  Full,       // the leg subtree's root (with the root's path), spine, neck, head, arms, legs
  UpperBody,  // neck, head and arms only, no root motion: a centaur's human half
};

struct RetargetOptions {
  RetargetScope scope = RetargetScope::Auto;
  double fps = 30.0;  // output keys per second (CMU BVH is 120 fps; 30 keeps files small)
  // Turn the motion about +Y so that the performer's first-frame heading is +Z, the canonical
  // forward; false keeps the heading the capture had.
  bool face_forward = true;
  std::string name;  // clip name; empty: the BVH clip's
  // Hold each stance foot in place by IK (stances from the capture's own feet, see plant_feet);
  // false leaves the feet where the copied rotations put them.
  bool plant_feet = true;
  ContactOptions contacts;
};

struct RetargetResult {
  Clip clip;
  std::vector<std::pair<std::string, std::string>> mapped;  // (BVH joint, target joint)
  double scale = 1.0;  // target leg length / BVH leg length, applied to the root's path
  bool upper_body = false;
  std::string root;    // the target joint the capture's root path drives (empty: none, upper body)
  FootSlip foot_slip;  // stance foot slip before and after planting (zero stances: none found)
};

// The (family, role) a BVH joint name stands for, e.g. "LeftUpLeg" -> ("leg.L", "upper"); an empty
// family for names outside the table. has_collar: the skeleton names its clavicles *Collar, so
// *Shoulder is the upper arm (the cgspeed CMU conversion) rather than the clavicle (CMU's own).
std::pair<std::string, std::string> bvh_joint_role(const std::string& name, bool has_collar);

// bvh: a model io::load_model read from a .bvh (skeleton and one clip). Errors (BadInput): no clip
// in bvh, no BVH joint that maps onto a target joint, a target without a skeleton.
Result<RetargetResult> retarget_bvh(const RiggedModel& bvh, const RiggedModel& target, const RetargetOptions& opts = {});

}  // namespace chimera
