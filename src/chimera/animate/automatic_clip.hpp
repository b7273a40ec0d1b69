// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The motion a creature gets when nobody picks one (`chimera animate` without a motion flag, and
// every evolve suggestion): its sources' clips carried over when it has any, else a walk when it
// has legs (its tail and wings moving on top), else a wing flap, else a tail sway.
#include <string>

#include "chimera/animate/gait.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct AutomaticClip {
  Clip clip;
  std::string mode;  // "carry", "walk", "trot", "flap" or "tail_sway"
  // Gait modes: the gait's legs, period (s), speed (units/s) and crouch; and what was layered on.
  int legs = 0;
  double period = 0.0, speed = 0.0, crouch = 0.0;
  bool tail = false, wings = false;
};

// A gait of `kind` with the creature's tail swaying at the gait's period and its wings beating
// lightly (10 degrees, twice per cycle) on top. Errors: those of gait (no legs).
Result<AutomaticClip> gait_with_layers(const RiggedModel& m, GaitKind kind);

// The automatic choice described above. Errors (BadInput): a model without a skeleton, or with no
// clip, no source clip and no joint labelled leg, wing or tail.
Result<AutomaticClip> automatic_clip(const RiggedModel& m);

}  // namespace chimera
