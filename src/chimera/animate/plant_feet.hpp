// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Foot planting for retargeted motion: the stance phases come from the capture's own feet (low and
// slow), and during each stance the target's foot is held in one place by two-bone IK, blending in
// and out around it. Feet slide otherwise, because the target's thigh and shin are not in the
// capture's proportions even when the root path is scaled to its legs.
#include <Eigen/Geometry>
#include <vector>

#include "chimera/core/skeleton.hpp"

namespace chimera {

struct ContactOptions {
  // A capture foot is in contact when it is within `height` leg lengths of the lowest that foot
  // gets over the clip and its horizontal speed is under `speed` leg lengths per second. Ours: a
  // walking foot lifts 0.15-0.3 leg lengths and swings at 2-4 leg lengths/s; a planted one rolls
  // heel to toe, lifting the ankle a few hundredths.
  double height = 0.08;
  double speed = 0.6;
  double min_duration = 0.1;  // s; shorter runs of contact are noise
};

// Per key time, whether the capture foot at `path[k]` (model space, +Y up) is in contact.
std::vector<bool> foot_contacts(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& times, double leg_length,
                                const ContactOptions& o = {});

struct PlantLeg {
  int hip = -1, knee = -1, foot = -1;  // target joints: thigh, shin, ankle
  double length = 0.0;                 // hip to foot at rest
  std::vector<bool> contact;           // per key: stance (from foot_contacts on the capture)
};

struct PlantOptions {
  double blend = 0.12;  // s over which the IK fades in before and out after a stance
};

struct FootSlip {
  int stances = 0;
  // The largest distance a foot moves from where its stance began, during the stance (keys in
  // contact), in model units and in that leg's lengths; before planting (the retarget's own) and after.
  double before = 0.0, before_legs = 0.0;
  double after = 0.0, after_legs = 0.0;
};

// The slip of the legs' feet over their stances in `poses` (one pose of local transforms per key).
FootSlip measure_slip(const Skeleton& s, const std::vector<std::vector<Trs>>& poses, const std::vector<PlantLeg>& legs);

// Holds each foot, during each stance, at the mean of its positions over the stance (the smallest
// correction), by two-bone IK on hip and knee; the foot keeps its model-space rotation. Returns the
// slip before and after.
FootSlip plant_feet(const Skeleton& s, const std::vector<double>& times, std::vector<std::vector<Trs>>& poses,
                    const std::vector<PlantLeg>& legs, const PlantOptions& o = {});

}  // namespace chimera
