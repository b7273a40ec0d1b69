// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A standing motion: the creature looks around and gestures while its legs stay planted, the
// clip to pose a figure from that has to stand on a table (a walk's frames mostly rest on one
// foot). The Fox's "Survey" clip is the model: head turning, body still.
#include <string>

#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct SurveyOptions {
  double period = 4.0;         // s: look left, back, right, back
  double look_deg = 30;        // head and neck chain, about the up axis, shared down the chain
  double nod_deg = 10;         // head chain, about the side axis, twice per cycle
  double arm_raise_deg = 35;   // arms (and wings) forward and up, one side then the other
  double tail_deg = 15;        // tail, side to side, shared down the chain
  double fps = 30.0;
  std::string name = "survey";
};

// Drives the chains labelled neck/head, arm, wing and tail; legs (leg, foreleg, hindleg) keep
// their rest rotation. Errors (BadInput): nothing to move (no head, neck, arm, wing or tail).
Result<Clip> survey_motion(const RiggedModel& m, const SurveyOptions& o = {});

}  // namespace chimera
