// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The automatic plausibility term of a suggestion's fitness (issue 5: "an automatic plausibility
// term can add to it"): does the creature stand, and are its parts in proportion?
#include "chimera/core/model.hpp"

namespace chimera {

struct PlausibilityOptions {
  // Vertices within this fraction of the height above the lowest point touch the ground.
  double contact_band = 0.02;
  // Balance: 1 while the centre of mass (of the solid) projects inside the bounding rectangle of
  // the contact points on the ground, falling linearly to 0 at this fraction of the bounding
  // diagonal outside it. Ours: a tenth of the size is a lean a stiff print would not survive.
  double balance_falloff = 0.1;
  // Proportion: the largest part other than hips and torso against hips plus torso by area; 1 up
  // to ratio_ok, falling linearly to 0 at ratio_bad. Ours, from the repository: the largest limb or
  // head of the bundled characters is 0.4 to 3.6 times its hips+torso area (Frankie's head).
  double ratio_ok = 4.0, ratio_bad = 8.0;
};

struct Plausibility {
  double balance = 0, proportion = 0;
  double score = 0;  // mean of the two, in [0, 1]
};

Plausibility plausibility(const RiggedModel& m, const PlausibilityOptions& opts = {});

}  // namespace chimera
