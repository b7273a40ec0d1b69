// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Procedural walk and trot for any number of leg pairs: feet follow a stepping schedule, planted
// on the ground during stance, and each leg chain reaches its foot by two-bone analytic IK.
#include <string>
#include <vector>

#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

enum class GaitKind { Walk, Trot };

struct GaitOptions {
  GaitKind kind = GaitKind::Walk;
  // Fraction of the cycle a foot is on the ground. Ours: 0.6 for a walk (always two feet or more
  // down, as in slow mammal walks), 0.5 for a trot (diagonal pairs alternate). <= 0 picks these.
  double duty = 0.0;
  // Distance the body moves per cycle, in leg lengths (mean hip-to-foot rest distance). Ours:
  // 0.8 (walk) and 1.1 (trot), short enough that a leg reaches both ends of its stance after the
  // crouch below. <= 0 picks these.
  double stride = 0.0;
  // Cycle period in seconds for a 1 m leg, scaled by sqrt(leg length in metres) (pendulum
  // scaling, dynamic similarity). Ours: 1.1 s walk, 0.7 s trot.
  double period_1m = 0.0;
  double lift = 0.12;     // swing foot clearance, in leg lengths
  double bob = 0.015;     // body bob amplitude, in leg lengths (twice per cycle)
  double reach = 0.97;    // the longest a leg may stretch, as a fraction of its two bones' length
  // A planted foot joint sits at least this far (in leg lengths) above the ground. Ours: the keys
  // put it exactly there, and the interpolated frames between 30 fps keys sag by up to ~3e-4 leg
  // lengths (the chord of the hip's turn), which must not take it below y = 0.
  double ground_clearance = 0.001;
  double fps = 30.0;
  int cycles = 1;
  std::string name;       // clip name; empty: "walk" or "trot"
};

struct GaitLeg {
  std::vector<int> chain;  // leg joints, root first
  int hip = -1, knee = -1, foot = -1;  // the IK's three joints (foot = chain end)
  int side = 0;
  double phase = 0.0;      // fraction of the cycle when its stance starts
  double length = 0.0;     // hip to foot at rest
};

struct GaitResult {
  Clip clip;
  std::vector<GaitLeg> legs;
  double period = 0.0, speed = 0.0, crouch = 0.0, duty = 0.0;
  // Where each leg's foot is planted during each stance (model space): the targets the IK met.
  // stance_of(leg, t) says which plant a time belongs to (-1 in swing).
  std::vector<std::vector<Eigen::Vector3d>> plants;
  int stance_of(int leg, double t) const;
};

// Legs are the chains labelled leg, foreleg or hindleg (see limb_chains); pairs are ranked back to
// front by hip z (canonical +Z forward, +Y up, ground y = 0). Walk: left legs in a back-to-front
// wave (pair i at i/(2n) of the cycle), right legs half a cycle later; trot: pair i at
// (i mod 2)/2, so diagonal legs step together (a tripod for six legs). The body moves along +Z at
// constant speed, lowered so every leg reaches its stance ends, and bobs. Errors (BadInput): no leg.
Result<GaitResult> gait(const RiggedModel& m, const GaitOptions& opts = {});

}  // namespace chimera
