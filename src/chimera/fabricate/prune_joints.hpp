// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Which joints become mechanical joints (paper section 5.1, Figure 6).
#include <string>
#include <vector>

#include "chimera/core/skeleton.hpp"
#include "chimera/fabricate/fit_joint_sphere.hpp"

namespace chimera {

struct PruneOptions {
  double distance_factor = 1.2;  // rule 1: d_ij < 1.2 (r_i + r_j), the paper's constant
  // Rule 2: static when rho / #poses is below the value of a 10 degree rotation, 4 (1 - cos 10deg).
  // The paper gives no number; 10 degrees is about what a friction joint's play would hide.
  double static_rho_per_pose = 0.0607;
  // Rule 3: the paper's A_min = 0.179 is in its normalized units; at print scale we take the
  // circular section that still houses the smallest mechanism: pi (2/0.85 + 0.4 + 0.6 + 1.6)^2
  // = 77 mm^2 for a 2 mm ball filling 85% of the room, 0.4 mm clearance, 0.6 mm bumps and a
  // 1.6 mm wall (docs/FABRICATE.md). Areas are in the caller's units. The mechanism's fit is
  // checked again at its actual site (fabricate_model), where non-circular sections show.
  double min_area = 77.0;
};

// Everything the rules look at, one entry per joint.
struct JointFacts {
  double rho = 0.0;             // motion_extent
  int poses = 1;                // how many poses rho sums over
  JointSphere sphere;           // fit_joint_sphere
  double section_area = 0.0;    // cross-section at the joint (0: none found)
  int mirror = -1;              // the symmetric partner, -1 when none
  bool critical = false;        // first joint of a semantic part other than the torso
  bool user = false;            // named by the user (--keep-joint)
  std::string part;             // the part label the joint starts, for the reason
};

struct JointDecision {
  bool keep = false;
  std::string reason;  // one line: which rule decided
};

// Roots are always kept (they carry the torso piece). Critical and user-named joints are kept
// regardless, with their mirror. Otherwise rule 3 (section too small), then rule 2 (static), then
// rule 1 (too close to a kept neighbour and moving less, decided in increasing order of rho) remove
// a joint. A symmetric pair is decided once, on the pair's larger rho and smaller section, so both
// sides stay alike.
std::vector<JointDecision> prune_joints(const Skeleton& s, const std::vector<JointFacts>& facts,
                                        const PruneOptions& o = {});

}  // namespace chimera
