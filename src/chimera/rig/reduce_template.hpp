// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A skeleton template's reduced skeleton (Baran and Popovic 2007, section 3.2): the root, the
// branch joints and the ends are kept; the degree-2 joints between them form the chain of each
// reduced bone, whose length, direction and angular tolerance the embedding's penalties use.
#include <Eigen/Core>
#include <vector>

#include "chimera/rig/skeleton_templates.hpp"

namespace chimera {

struct ReducedBone {
  int parent = -1;          // reduced joint index of the bone's start
  int child = -1;           // reduced joint index of the bone's end
  std::vector<int> chain;   // template joints after the start up to the end, in order
  double length = 0.0;      // template chain length (height 1)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  // unit, start to end
  double tolerance = 0.5;   // radians
  bool optional = false;
};

struct ReducedSkeleton {
  std::vector<int> joints;      // template joint of each reduced joint; [0] is the root
  std::vector<int> bone_to;     // reduced joint -> index of the bone ending there (-1 for the root)
  std::vector<ReducedBone> bones;
  std::vector<int> mirror;      // reduced joint -> mirror reduced joint
};

// ReducedSkeleton joints in template order (parents precede children); bones one per non-root reduced
// joint, in the same order.
ReducedSkeleton reduce_template(const SkeletonTemplate& t);

}  // namespace chimera
