// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A procedural wing flap: each wing chain beats about the body's forward axis, the outer joints
// following with a lag so that the wing bends through the stroke.
#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct WingFlapOptions {
  double period = 0.6;      // s; ours, a slow large-bird beat (a crow's is about 0.2 s, a heron's 0.4)
  double amplitude_deg = 35;  // root stroke half-angle; up and down about the rest pose
  double outer_deg = 15;    // extra bend of each further joint, lagging by `lag` of the cycle
  double lag = 0.1;
  double fps = 30.0;
  int cycles = 2;
  std::string name = "flap";
};

// Wings are the chains labelled wing.L / wing.R (see limb_chains); a left wing (+X) turns about +Z
// so that its tip rises, a right one mirrored, both in phase. Errors (BadInput): no wing.
Result<Clip> wing_flap(const RiggedModel& m, const WingFlapOptions& opts = {});

}  // namespace chimera
