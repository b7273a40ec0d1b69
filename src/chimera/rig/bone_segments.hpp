// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Bones as line segments in model space, the geometry bone heat measures distances to.
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skeleton.hpp"

namespace chimera {

struct BoneSegment {
  int joint = -1;  // the joint whose weight this bone carries: the segment's start joint
  int child = -1;  // the end joint, or -1 for the extension of a leaf joint
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // start (the joint's position)
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // end (may equal a)
};

struct BoneSegmentOptions {
  // A leaf joint would otherwise own no segment and get no weight, so it gets one continuing its
  // parent bone's direction for this fraction of that bone's length. Half a bone covers a head or a
  // hand beyond its joint without reaching past a typical extremity; bone_heat also shortens it to
  // stay inside the mesh.
  double leaf_fraction = 0.5;
};

// #J by 3 joint positions at bind time (the translation of each inverse bind matrix's inverse), the
// pose the mesh's vertices are in. Call rebind_to_rest first on a skeleton built by hand.
MatrixX3d bind_joint_positions(const Skeleton& s);

// One segment per (joint, child) pair, plus one per leaf joint, ordered by joint. Every joint owns at
// least one segment. A leaf whose ancestors all coincide with it gets a point segment. P is #J by 3.
std::vector<BoneSegment> bone_segments(const Skeleton& s, const MatrixX3d& P, const BoneSegmentOptions& opts = {});

// Closest point to p on the segment, and its distance.
Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const BoneSegment& s);
double distance_to_segment(const Eigen::Vector3d& p, const BoneSegment& s);

}  // namespace chimera
